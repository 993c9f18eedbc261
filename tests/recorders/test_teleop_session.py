"""Teleoperated recording end to end: a bridge serves the PyBullet rig on loopback, a scripted LeRobot
teleoperator drives it through graspbench's operator session, and the dataset is a valid LeRobot dataset."""

from __future__ import annotations

import re

import numpy as np
import pytest

from tests import NO_PYBULLET

pytest.importorskip("pybullet", reason=NO_PYBULLET)

import graspbench  # noqa: E402
from graspbench.data.outcome import label_of  # noqa: E402
from graspbench.data.validate import validate  # noqa: E402
from recorders.net.bridge import Bridge, OperatorLabelled, _rig  # noqa: E402
from recorders.net.client import NetRig  # noqa: E402
from recorders.teleop.keys import ScriptedKeysTeleop, ScriptedKeysTeleopConfig  # noqa: E402
from recorders.teleop.robot import GraspRigRobot, GraspRigRobotConfig  # noqa: E402
from recorders.teleop.session import SessionConfig, run_session  # noqa: E402

TOKEN = "teleop-test-token"
OBJECTS = ("sphere@1.00", "box@1.25")  # the staged test holds the sphere and drops the big box from this approach


APPROACH = 30  # w presses (4 mm each) from the pre-grasp start (about -0.25 m) to a grasp near the palm


def trial(*decision: str) -> list[str]:
    """Keys of one trial: approach, close, wait (closing ends within max_close_s = 3 s = 300 steps), then decide."""
    return ["w"] * APPROACH + ["c"] + [""] * 320 + list(decision) * 3


def _session(tmp_path, steps, *, out=None, rig=None, **config):
    lines = []
    robot = GraspRigRobot(GraspRigRobotConfig(rig=rig, calibration_dir=tmp_path / "calibration"))
    teleop = ScriptedKeysTeleop(ScriptedKeysTeleopConfig(steps=steps, calibration_dir=tmp_path / "calibration"))
    cfg = SessionConfig(
        out=out or tmp_path / "teleop",
        objects=OBJECTS,
        per_object=3,
        outcome="staged",
        rig_name="net:pybullet",
        **config,
    )
    return run_session(robot, teleop, cfg, screen=lines.append), lines


@pytest.fixture
def bridge():
    with Bridge(_rig("pybullet", 100), token=TOKEN) as b:
        yield b


def test_a_scripted_teleoperator_records_five_labelled_trials_over_the_bridge(bridge, tmp_path):
    address = f"{bridge.address[0]}:{bridge.address[1]}"
    steps = trial("k") + trial("x") + trial("k") + trial("g") + trial("k") + trial("k") + trial("k") + ["q"]
    out, screens = _session(tmp_path, steps, rig=NetRig(address, token=TOKEN))
    assert validate(out) == []
    ds = graspbench.load(out)
    eps = ds.episodes
    assert len(eps) == 5 and set(eps.label) == {"stable", "unstable"}
    assert sorted(eps.object_id) == sorted(["sphere@1.00"] * 3 + ["box@1.25"] * 2)
    assert (eps.strategy == "teleop").all() and (eps.rig == "net:pybullet").all()
    assert (eps.length >= 10).all()  # first contact to steady state, 0.2 s at least, at the recipes' 50 fps
    assert graspbench.load(out).info["fps"] == 50  # the bridge streams at 100 Hz: resampled by the rig's clock
    assert (eps.label == [label_of(s, "staged") for s in eps.stage]).all()  # the recipes' rule
    assert max(float(v.max()) for v in ds.tactile().values()) > 20  # the pads felt the objects
    assert len(ds.lerobot) == int(eps.length.sum())  # LeRobotDataset reads it
    assert not (tmp_path / "teleop.session").exists()
    with np.load(out / "streams" / "episode_000004.npz") as z:  # when each stream's reading was taken
        assert len(z["t"]) == eps.length[4] and z["stamp.object"].max() <= z["t"].max()
        assert 0 <= z["alignment_error_s"].max() <= 1 / 30 + 1e-9  # the tracker runs at 30 Hz, the pads at 100
        assert np.allclose(np.diff(z["t"]), 0.02)  # every other frame of the 100 Hz stream
    screen = "\n".join(screens[-1])
    assert "kept 5: stable 3, unstable 2" in screen and "sphere@1.00 3/3 (3 stable, 0 unstable)" in screen
    assert "box@1.25 2/3 (0 stable, 2 unstable)" in screen
    decided = [float(m) for s in screens if "phase: decide" in s[0] for m in re.findall(r"distance ([0-9.]+) m", s[2])]
    assert decided and max(decided) < 1.0  # the dropped box is shown where the test left it, not falling on
    fates = [line for s in screens for line in s if line.startswith("last: ")]
    for confirmed in ("kept trial 1: ", "discarded trial 2", "redo trial 3: a new scene on", "kept trial 5: "):
        assert any(confirmed in f for f in fates), confirmed


def test_a_pushed_object_and_a_k_without_contact_are_said_on_the_screen(tmp_path):
    pushing = ["w"] * (2 * APPROACH) + [""] * 80 + ["c"] + [""] * 320 + ["1", "x", "x"]  # driven on into the sphere
    in_the_air = ["c"] + [""] * 450 + ["k", "x", "x"]  # closed at the start: nothing touched (3 s to give up)
    out, screens = _session(tmp_path, pushing + in_the_air + ["q"], rig=_NoOutcome())
    fates = " ".join(line for s in screens for line in s if line.startswith("last: "))
    pushed = [int(mm) for mm in re.findall(r"object pushed ([0-9]+) mm from where it stood", fates)]
    assert pushed and max(pushed) > 50, fates[-400:]  # the hand shoved it on some 90 mm while the wrist "applied"
    assert "k: trial 1 had no contact, nothing to keep (g redo, x discard)" in fates
    assert "discarded trial 1" in fates and out is None  # nothing kept, nothing written


def test_an_untouched_object_is_not_reported_pushed(tmp_path):
    """The tracker's 2 mm noise an axis is no push: nothing on the screen for a wrist left alone."""
    out, screens = _session(tmp_path, [""] * 150 + ["w"] * 3 + [""] * 100, rig=_NoOutcome())
    assert len(screens) > 5 and not any("object pushed" in line for s in screens for line in s)


def _NoOutcome():
    """The live rig as hardware is: it cannot run an outcome test by itself, the operator labels it."""
    return OperatorLabelled(_rig("pybullet", 100))


def test_the_operator_labels_where_the_rig_cannot_and_a_second_session_appends(tmp_path):
    out, screens = _session(tmp_path, trial("2", "4", "k") + trial("1", "k") + ["q"], rig=_NoOutcome())
    eps = graspbench.load(out).episodes
    assert list(eps.label) == ["stable", "unstable"] and list(eps.stage) == ["rotated", "reached"]
    assert any("stage lifted -> rotated, so stable" in line for s in screens for line in s)  # corrected before k
    out2, screens = _session(tmp_path, trial("2", "k") + ["q"], rig=_NoOutcome(), out=out)
    eps = graspbench.load(out2).episodes
    assert list(eps.label) == ["stable", "unstable", "unstable"] and validate(out2) == []
    assert "kept 3:" in "\n".join(screens[-1])  # the count includes the episodes already in --out
    assert sorted(p.name for p in (out2 / "streams").iterdir()) == [f"episode_00000{i}.npz" for i in range(3)]
    assert not any(p.name.endswith((".old", ".new", ".merged")) for p in tmp_path.iterdir())


def test_a_killed_session_resumes_with_every_kept_trial_and_no_half_trial(tmp_path):
    rig = _NoOutcome()
    # the session "dies" mid-trial: the scripted keys stop (q) while the third trial is closing
    steps = trial("5", "k") + trial("1", "k") + ["w"] * APPROACH + ["c"] + [""] * 5
    robot = GraspRigRobot(GraspRigRobotConfig(rig=rig, calibration_dir=tmp_path / "calibration"))
    teleop = ScriptedKeysTeleop(ScriptedKeysTeleopConfig(steps=steps, calibration_dir=tmp_path / "calibration"))
    cfg = SessionConfig(out=tmp_path / "killed", objects=OBJECTS, per_object=3, rig_name="net:pybullet")
    from recorders.teleop.session import OperatorSession

    robot.connect()
    teleop.connect()
    session = OperatorSession(robot, teleop, cfg, screen=lambda lines: None)
    session._write = lambda: None  # as if killed before the dataset is written: only checkpoints exist
    session.run()
    robot.disconnect()
    (session.trials / "00002.npz.tmp").write_bytes(b"half a checkpoint, as a kill leaves it")
    assert sorted(p.name for p in session.trials.iterdir()) == [
        "00000.npz",
        "00000.streams",
        "00001.npz",
        "00001.streams",
        "00002.npz.tmp",
    ]
    out, _ = _session(tmp_path, trial("4", "k") + ["q"], rig=_NoOutcome(), out=tmp_path / "killed")
    eps = graspbench.load(out).episodes
    assert list(eps.label) == ["stable", "unstable", "stable"] and validate(out) == []
    np.testing.assert_array_equal(eps.stage, ["pushed", "reached", "rotated"])


def test_the_rig_takes_lerobot_end_effector_actions_as_keyboard_ee_and_gamepad_emit_them(tmp_path):
    from recorders.pybullet_rig.live import LivePyBulletRig

    robot = GraspRigRobot(GraspRigRobotConfig(rig=LivePyBulletRig(obj="sphere@1.00"), calibration_dir=tmp_path / "cal"))
    robot.connect()
    try:
        obs = robot.get_observation()
        assert set(obs) == set(robot.observation_features)
        assert obs["tactile.finger1_proximal"].shape == robot.observation_features["tactile.finger1_proximal"]
        start = robot.wrist.copy()
        assert robot.send_action({"delta_x": 1.0, "delta_y": 0.0, "delta_z": -1.0, "gripper": 1.0}) == {
            "delta_x": 1.0,
            "delta_y": 0.0,
            "delta_z": -1.0,
        }
        np.testing.assert_allclose(robot.wrist[:3] - start[:3], [0.004, 0.0, -0.004])
        assert robot.fates == ["wrist +x -z 4 mm: applied"]
        assert robot.send_action({"delta_x": 0.0, "delta_y": 0.0, "delta_z": 0.0, "gripper": 0.0}) == {"gripper": 0.0}
        assert robot.closed and robot.rig.sim.hand.torques.max() > 0
        for _ in range(50):
            robot.get_observation()
        # the start is a pre-grasp pose: closing there grasps nothing, the pads read noise only
        assert max(float(v.max()) for v in robot.frame.tactile.values()) < 2.0 and not robot.rig.sim.in_contact()
        robot.reset_scene("sphere@1.00")
        for _ in range(APPROACH):
            robot.send_action({"delta_x": 1.0})
            robot.get_observation()
        robot.send_action({"gripper": 0.0})
        for _ in range(50):
            robot.get_observation()
        assert max(float(v.max()) for v in robot.frame.tactile.values()) > 20  # closed on the sphere
        assert robot.send_action({"gripper": 2.0}) == {"gripper": 2.0} and not robot.closed
        far = {"delta_x": 1.0}
        for _ in range(200):  # past the workspace edge the wrist stops, as an arm's limits hold it
            robot.send_action(far)
        assert robot.wrist[0] == robot.rig.limits().workspace[1][0]
        assert robot.fates == ["wrist +x: clipped, at the workspace limit x <= +0.50 m; not moved"]
    finally:
        robot.disconnect()


def test_the_gamepad_without_a_device_is_a_one_line_error_and_records_nothing(tmp_path):
    """LeRobot's gamepad teleoperator drives the wrist where the machine has one; these machines have none."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    try:
        import pygame

        pygame.init()
        pygame.joystick.init()
        if pygame.joystick.get_count():
            pytest.skip("a gamepad is connected: the error path cannot be shown here")
    except ImportError:
        pass
    cli = Path(sys.executable).with_name("graspbench")
    proc = subprocess.run(
        [
            str(cli),
            "record",
            "--rig",
            "net",
            "--address",
            "127.0.0.1:1",
            "--teleop",
            "gamepad",
            "--out",
            str(tmp_path / "gp"),
        ],
        capture_output=True,
        text=True,
        env={**os.environ, "GRASPBENCH_BRIDGE_TOKEN": TOKEN},
    )
    assert proc.returncode != 0 and "Traceback" not in proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "--teleop gamepad" in line and ("pygame" in line or "no gamepad" in line)
    assert not list(tmp_path.iterdir())


def test_a_command_the_rig_refuses_is_a_fate_on_the_screen_and_moves_nothing(tmp_path):
    from recorders.pybullet_rig.live import LivePyBulletRig
    from recorders.rig import CommandError

    class Refusing(LivePyBulletRig):
        def send(self, cmd):
            if "preshape" in cmd:
                raise CommandError("command preshape: the preshape motor is disabled")
            return super().send(cmd)

    robot = GraspRigRobot(GraspRigRobotConfig(rig=Refusing(obj="sphere@1.00"), calibration_dir=tmp_path / "cal"))
    robot.connect()
    try:
        before = robot.rig.sim.hand.preshape_angle
        assert robot.send_action({"preshape": 1.0}) == {}
        assert robot.fates == ["preshape: refused (command preshape: the preshape motor is disabled)"]
        assert robot.rig.sim.hand.preshape_angle == before
    finally:
        robot.disconnect()
