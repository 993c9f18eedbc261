"""A graspbench rig as a LeRobot ``Robot``, so LeRobot's teleoperators drive its wrist and hand.

:class:`GraspRigRobot` wraps any :class:`~recorders.rig.Rig` (the live PyBullet rig, or the network
rig in front of hardware). Its actions are LeRobot's end-effector ones, exactly what
``keyboard_ee`` and ``gamepad`` teleoperators emit: ``delta_x``, ``delta_y``, ``delta_z`` in
{-1, 0, 1} (one ``step_m`` of wrist motion each, world frame) and ``gripper`` (0 close, 1 stay,
2 open: close with the rig's constant grasp torques, open the fingers). Grasping needs more than a
gripper: an optional ``preshape`` action (rad) sets the preshape joint. Observations are the rig's
frame flattened LeRobot's way (one entry per joint and pose coordinate, one ``(rows, cols)`` array
per pad); the frame itself stays available as :attr:`GraspRigRobot.frame` for graspbench's
recording loop, since ``lerobot-record`` cannot store 2-D tactile arrays.

Examples
--------
>>> from recorders.pybullet_rig.live import LivePyBulletRig
>>> robot = GraspRigRobot(GraspRigRobotConfig(rig=LivePyBulletRig()))  # doctest: +SKIP
>>> robot.connect(); robot.send_action({"delta_x": 1, "delta_y": 0, "delta_z": 0, "gripper": 1})  # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from lerobot.robots.config import RobotConfig
from lerobot.robots.robot import Robot

from recorders.rig import CommandError, Rig

POSE_NAMES = ("x", "y", "z", "qx", "qy", "qz", "qw")


@RobotConfig.register_subclass("graspbench_rig")
@dataclass(kw_only=True)
class GraspRigRobotConfig(RobotConfig):
    rig: Rig | None = None  # the rig to drive; built by the caller (a NetRig, a LivePyBulletRig, ...)
    step_m: float = 0.004  # wrist motion per unit of delta_x/y/z per control step
    calibration_dir: Path | None = field(default_factory=lambda: Path.home() / ".cache" / "graspbench" / "lerobot")


class GraspRigRobot(Robot):
    """A :class:`~recorders.rig.Rig` behind LeRobot's ``Robot`` interface (see the module docstring)."""

    config_class = GraspRigRobotConfig
    name = "graspbench_rig"

    def __init__(self, config: GraspRigRobotConfig):
        super().__init__(config)
        if config.rig is None:
            raise ValueError("GraspRigRobotConfig.rig: give the rig to drive")
        self.config, self.rig = config, config.rig
        self.frame = None
        self.wrist: np.ndarray | None = None
        self.closed = False
        self.fates: list[str] = []  # what became of the last send_action's commands
        self._connected = False

    # --- features ----------------------------------------------------------------------------------
    @property
    def observation_features(self) -> dict:
        hand = self.rig.describe()
        out: dict[str, Any] = {f"{j}.pos": float for j in hand.joint_names}
        out |= {f"wrist.{n}": float for n in POSE_NAMES} | {f"object.{n}": float for n in POSE_NAMES}
        out |= {f"tactile.{p.name}": p.shape for p in hand.pads}
        return out

    @property
    def action_features(self) -> dict:
        return {"delta_x": float, "delta_y": float, "delta_z": float, "gripper": float, "preshape": float}

    # --- lifecycle ---------------------------------------------------------------------------------
    @property
    def is_connected(self) -> bool:
        return self._connected

    def connect(self, calibrate: bool = True) -> None:
        self.rig.connect()
        self._connected = True
        self.frame = self.rig.read()
        self.wrist = np.array(self.frame.wrist_pose, float)

    @property
    def is_calibrated(self) -> bool:
        return True  # the rig's own drivers calibrate; nothing here to calibrate

    def calibrate(self) -> None:
        pass

    def configure(self) -> None:
        pass

    def disconnect(self) -> None:
        if self._connected:
            self.rig.disconnect()
            self._connected = False

    # --- control -----------------------------------------------------------------------------------
    def get_observation(self) -> dict[str, Any]:
        self.frame = frame = self.rig.read()
        hand = self.rig.describe()
        obs: dict[str, Any] = {f"{j}.pos": float(v) for j, v in zip(hand.joint_names, frame.joints)}
        obs |= {f"wrist.{n}": float(v) for n, v in zip(POSE_NAMES, frame.wrist_pose)}
        obs |= {f"object.{n}": float(v) for n, v in zip(POSE_NAMES, frame.object_pose)}
        obs |= {f"tactile.{name}": image for name, image in frame.tactile.items()}
        return obs

    def send_action(self, action: dict[str, Any]) -> dict[str, Any]:
        """Move the wrist by the deltas, close or open on ``gripper``, set ``preshape``; returns what was sent.

        What became of each command is in :attr:`fates` (one line each, for the operator's screen):
        applied; clipped at a workspace limit (the wrist goes to the limit, named); or refused by the
        rig (its reason), in which case nothing moved.
        """
        sent: dict[str, Any] = {}
        self.fates: list[str] = []
        delta = np.array([float(action.get(k, 0.0) or 0.0) for k in ("delta_x", "delta_y", "delta_z")])
        if np.any(delta):
            target = self.wrist.copy()
            target[:3] += np.clip(delta, -1, 1) * self.config.step_m
            lo, hi = (np.asarray(b, float) for b in self.rig.limits().workspace)
            clipped = np.clip(target[:3], lo, hi)
            what = "wrist " + " ".join(f"{'+' if d > 0 else '-'}{axis}" for axis, d in zip("xyz", delta) if d)
            limits = [
                f"{axis} {'>=' if t < lo_ else '<='} {lo_ if t < lo_ else hi_:+.2f} m"
                for axis, t, lo_, hi_ in zip("xyz", target[:3], lo, hi)
                if t < lo_ or t > hi_
            ]
            target[:3] = clipped
            if np.allclose(target[:3], self.wrist[:3]):
                self.fates.append(f"{what}: clipped, at the workspace limit {', '.join(limits)}; not moved")
            elif self._send({"wrist": target.tolist()}, what):
                self.wrist = target
                sent |= dict(zip(("delta_x", "delta_y", "delta_z"), delta.tolist()))
                step = f"{self.config.step_m * 1000:g} mm"
                at_limit = f"{what}: clipped at the workspace limit {', '.join(limits)}"
                self.fates.append(at_limit if limits else f"{what} {step}: applied")
        gripper = action.get("gripper", 1.0)
        if gripper is not None and round(float(gripper)) == 0 and not self.closed:
            if self._send({"close": None}, "close"):
                self.closed, sent["gripper"] = True, 0.0
                self.fates.append("close: applied")
        elif gripper is not None and round(float(gripper)) == 2 and self.closed:
            if self._send({"open": True}, "open"):
                self.closed, sent["gripper"] = False, 2.0
                self.fates.append("open: applied")
        if action.get("preshape") is not None:
            value = float(action["preshape"])
            if self._send({"preshape": value}, "preshape"):
                sent["preshape"] = value
                self.fates.append(f"preshape {np.rad2deg(value):.0f} deg: applied")
        return sent

    def _send(self, cmd: dict, what: str) -> bool:
        """Send one command; a refusal is a fate on the screen, not an exception (nothing moved)."""
        try:
            self.rig.send(cmd)
            return True
        except CommandError as exc:
            self.fates.append(f"{what}: refused ({exc})")
            return False

    def reset_scene(self, obj: str | None = None) -> bool:
        """A simulated rig's new scene (with ``obj``); False when the rig cannot reset itself (hardware)."""
        try:
            self.rig.send({"reset": {"object": obj} if obj else {}})
        except CommandError:
            return False
        self.closed = False
        self.rig.drain()  # frames queued before the reset show the old scene
        self.frame = self.rig.read()
        self.wrist = np.array(self.frame.wrist_pose, float)
        return True
