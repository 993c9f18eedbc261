"""The network rig and teleoperation without physics: a bridge serves a replayed dataset on loopback.

These run in both environments, so the Python 3.12 one (lerobot 0.7, no pybullet) drives the wire
protocol, the bridge's checks, LeRobot's ``Robot``/``Teleoperator`` classes, the operator session,
its writer and its append (lerobot's ``merge_datasets``) end to end; the PyBullet versions of these
tests are in test_net_rig.py and test_teleop_session.py.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspbench
from graspbench.data import schema
from graspbench.data.validate import validate
from recorders.net.bridge import Bridge
from recorders.net.client import NetRig
from recorders.replay_rig import ReplayRig
from recorders.rig import CommandError
from recorders.teleop.keys import ScriptedKeysTeleop, ScriptedKeysTeleopConfig
from recorders.teleop.robot import GraspRigRobot, GraspRigRobotConfig
from recorders.teleop.session import SessionConfig, run_session

TOKEN = "replay-test-token"


@pytest.fixture
def bridge(synthetic_root):
    with Bridge(ReplayRig(synthetic_root), token=TOKEN) as b:
        yield b


def _address(b) -> str:
    return f"{b.address[0]}:{b.address[1]}"


@pytest.mark.smoke  # the room's test in the second environment's run (tests/conftest.py)
def test_the_client_reads_the_recorded_frames_through_the_bridge(bridge, synthetic_root):
    ds = graspbench.load(synthetic_root)
    pad = ds.hand.pads[0]
    recorded_tactile = ds.sequence(schema.tactile_key(pad.name)).split()[0]
    recorded_joints = ds.sequence(schema.STATE).split()[0]
    with NetRig(_address(bridge), token=TOKEN) as rig:
        assert rig.describe() == ds.hand
        rig.send({"close": None})
        rig.drain()
        frames = [rig.read() for _ in range(len(recorded_joints) + 3)]
    # the stream may have sent a few frames between close and drain: the last ones hold the episode's end
    np.testing.assert_array_equal(frames[-1].tactile[pad.name].reshape(-1), recorded_tactile[-1].reshape(-1))
    np.testing.assert_array_equal(frames[-1].joints, recorded_joints[-1].astype(float))
    assert [f.seq for f in frames] == list(range(frames[0].seq, frames[0].seq + len(frames)))


def test_the_bridge_refuses_out_of_range_commands_of_a_replayed_rig(bridge):
    with NetRig(_address(bridge), token=TOKEN) as rig:
        with pytest.raises(CommandError, match="preshape"):
            rig.send({"preshape": 9.0})
        with pytest.raises(CommandError, match="no episode of object"):
            rig.send({"reset": {"object": "teapot@1.00"}})
        assert rig.send({"outcome": "staged"})["stage"]


def test_a_teleoperated_session_records_the_replayed_trials_and_a_second_session_appends(
    bridge, synthetic_root, tmp_path
):
    ds = graspbench.load(synthetic_root)
    by_object = {str(o): e for o, e in ds.episodes.groupby("object_id")}
    # an object whose next two recorded episodes hold and fail: a dataset of one class does not validate
    obj = next(o for o, e in by_object.items() if e["label"].iloc[:2].nunique() == 2)
    expected = by_object[obj]

    def session(n_trials, out, per_object):
        steps = (["w"] * 3 + ["c"] + [""] * 80 + ["k"] * 3) * n_trials + ["q"]
        cal = tmp_path / "calibration"
        robot = GraspRigRobot(GraspRigRobotConfig(rig=NetRig(_address(bridge), token=TOKEN), calibration_dir=cal))
        teleop = ScriptedKeysTeleop(ScriptedKeysTeleopConfig(steps=steps, calibration_dir=cal))
        cfg = SessionConfig(out=out, objects=(obj,), per_object=per_object, outcome="staged", rig_name="net:replay")
        return run_session(robot, teleop, cfg, screen=lambda line: None)

    out = session(2, tmp_path / "teleop", per_object=2)
    assert validate(out) == []
    first = graspbench.load(out)
    assert len(first) == 2
    assert list(first.episodes["object_id"]) == [obj, obj]
    # each trial replays the next recorded episode of the object: its stage and label come back
    assert list(first.episodes["stage"]) == list(expected["stage"].iloc[:2])
    assert list(first.episodes["label"]) == list(expected["label"].iloc[:2])
    session(1, tmp_path / "teleop", per_object=3)  # tops the object up to 3: appends, through merge_datasets
    assert validate(out) == []
    assert list(graspbench.load(out).episodes["stage"]) == list(expected["stage"].iloc[:3])
