"""Faults during an operator's session over the network rig: which trials survive, and that the dataset loads.

Each test runs a real bridge (the PyBullet rig) on loopback and a scripted LeRobot teleoperator; the
fault hits while a trial is in progress, after some trials were kept.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.data.validate import validate  # noqa: E402
from graspbench.errors import GraspbenchError  # noqa: E402
from recorders.net.bridge import Bridge, _rig  # noqa: E402
from recorders.net.client import NetRig  # noqa: E402
from recorders.rig import RigFrame  # noqa: E402
from recorders.teleop.keys import ScriptedKeysTeleop, ScriptedKeysTeleopConfig  # noqa: E402
from recorders.teleop.robot import GraspRigRobot, GraspRigRobotConfig  # noqa: E402
from recorders.teleop.session import SessionConfig, run_session  # noqa: E402

TOKEN = "fault-test-token"
OBJECTS = ("sphere@1.00", "box@1.25")


def trial(*decision: str) -> list[str]:
    return ["w"] * 30 + ["c"] + [""] * 320 + list(decision) * 3  # from the pre-grasp start to a grasp


def _run(tmp_path, bridge, steps, *, timeout=2.0):
    robot = GraspRigRobot(
        GraspRigRobotConfig(
            rig=NetRig(f"{bridge.address[0]}:{bridge.address[1]}", token=TOKEN, timeout=timeout),
            calibration_dir=tmp_path / "cal",
        )
    )
    teleop = ScriptedKeysTeleop(ScriptedKeysTeleopConfig(steps=steps, calibration_dir=tmp_path / "cal"))
    cfg = SessionConfig(
        out=tmp_path / "trials", objects=OBJECTS, per_object=2, outcome="staged", rig_name="net:pybullet"
    )
    return run_session(robot, teleop, cfg, screen=lambda lines: None)


def _checkpoints(tmp_path) -> list[str]:
    return sorted(p.name for p in (tmp_path / "trials.session" / "trials").glob("*.npz"))


class _Faulty:
    """The live rig with a fault from frame ``at`` on (the frames of a trial in progress)."""

    def __init__(self, fault: str, at: int):
        self.rig, self.fault, self.at = _rig("pybullet", 100), fault, at
        self.reads = 0

    def __getattr__(self, name):
        return getattr(self.rig, name)

    def read(self) -> RigFrame:
        frame = self.rig.read()
        self.reads += 1
        if self.reads >= self.at:
            pad = next(iter(frame.tactile))
            if self.fault == "malformed" and self.reads % 7 == 0:
                frame.tactile[pad] = frame.tactile[pad][:, :5]  # a pad of the wrong shape
            elif self.fault == "malformed" and self.reads % 7 == 3:
                frame.joints = np.full_like(frame.joints, np.nan)  # joints that are not numbers
            elif self.fault == "stall" and self.reads == self.at:
                time.sleep(4.0)
        return frame


def _resume_and_check(tmp_path, kept_before: int):
    """A new bridge and session on the same --out: every kept trial is there, and the dataset loads."""
    with Bridge(_rig("pybullet", 100), token=TOKEN) as bridge:
        out = _run(tmp_path, bridge, trial("k") * 4 + ["q"])
    ds = graspbench.load(out)
    assert validate(out) == [] and len(ds.lerobot) == int(ds.lengths.sum())
    assert len(ds) >= kept_before + 1
    return ds


def test_the_bridge_going_away_mid_trial_keeps_every_kept_trial(tmp_path):
    bridge = Bridge(_rig("pybullet", 100), token=TOKEN).start()

    def pull_the_plug():  # once two trials are kept, while the third is being driven
        while len(list((tmp_path / "trials.session" / "trials").glob("*.npz"))) < 2:
            time.sleep(0.05)
        time.sleep(0.3)
        bridge.stop()

    threading.Thread(target=pull_the_plug, daemon=True).start()
    with pytest.raises(GraspbenchError, match=r"connection lost.*trials kept so far are in .*trials.session"):
        _run(tmp_path, bridge, trial("k") * 3 + ["q"])
    assert _checkpoints(tmp_path) == ["00000.npz", "00001.npz"]  # the trial in progress is not among them
    assert len(_resume_and_check(tmp_path, 2)) == 4


def test_a_stalled_stream_ends_the_session_with_a_clear_message(tmp_path):
    with Bridge(_Faulty("stall", at=400), token=TOKEN) as bridge:
        with pytest.raises(GraspbenchError, match="stream stalled"):
            _run(tmp_path, bridge, trial("k") * 3 + ["q"], timeout=1.0)
    kept = len(_checkpoints(tmp_path))
    assert kept >= 1
    _resume_and_check(tmp_path, kept)


def test_malformed_frames_are_dropped_and_the_trials_go_on(tmp_path):
    # both kinds in one session (a session costs some 20 s of real time): a wrong shape, then NaN joints
    with Bridge(_Faulty("malformed", at=1), token=TOKEN) as bridge:
        out = _run(tmp_path, bridge, trial("k") * 4 + ["q"])
    ds = graspbench.load(out)
    assert len(ds) == 4 and validate(out) == []
    assert np.isfinite(ds.sequence("observation.state").values).all()
