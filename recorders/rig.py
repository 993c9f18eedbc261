"""One interface for every rig, simulated or real: what a recording loop drives.

A :class:`Rig` connects, describes its hand (the core schema's
:class:`~graspbench.data.hand.HandDescription`) and its safe ranges (:class:`Limits`), reads the
latest synchronised :class:`RigFrame` (every stream with its own timestamp) and takes commands.
The PyBullet rig (:mod:`recorders.pybullet_rig.live`) and the network rig
(:mod:`recorders.net.client`, hardware behind a bridge) both implement it; a recording loop
does not know which one it drives.

Commands are small dicts, one action each, checked by :func:`check_command` before anything moves:

========================  ==========================================================
``{"wrist": [x, y, z, qx, qy, qz, qw]}``  move the wrist (metres, world frame; inside the workspace)
``{"preshape": rad}``     set the preshape ("7th") joint, within its limits
``{"close": [6 x N.m]}``  close the six flexion joints with these torques (``None``: the rig's default)
``{"open": true}``        open the hand
``{"outcome": kind}``     run the rig's own outcome test (``"lift"``, ``"staged"``, ``"tasks"``) if it has one
``{"reset": {...}}``      a simulated rig's new scene (e.g. ``{"object": "cylinder@1.00"}``)
========================  ==========================================================

Examples
--------
>>> from graspbench.data.hand import sdh_hand
>>> limits = Limits(joints={"preshape": (0.0, 1.5708)}, workspace=((-1, -1, 0), (1, 1, 1)), max_torque=5.0)
>>> check_command({"preshape": 2.0}, limits)
Traceback (most recent call last):
...
recorders.rig.CommandError: command preshape: 2 rad is outside the joint's limits [0, 1.5708]
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field

import numpy as np

from graspbench.data.hand import HandDescription
from graspbench.errors import GraspbenchError

STREAMS = ("tactile", "joints", "wrist", "object")
N_FLEXION = 6


class CommandError(GraspbenchError):
    """A command a rig refuses: malformed, out of range, or not something this rig can do."""


class RigError(GraspbenchError):
    """A rig that cannot be reached or stopped answering."""


@dataclass
class RigFrame:
    """The latest reading of every stream, each with the rig-clock time (s) it was taken at."""

    seq: int
    t: float  # the frame's time: when the rig assembled it
    tactile: dict[str, np.ndarray]  # kPa per pad, (rows, cols) float32
    joints: np.ndarray  # rad, the hand description's joint order
    wrist_pose: np.ndarray  # x, y, z, qx, qy, qz, qw
    object_pose: np.ndarray  # as the tracker sees it
    stamps: dict[str, float] = field(default_factory=dict)  # stream -> time of its reading

    def alignment_error(self) -> float:
        """How far (s) the oldest stream's reading lies from the frame time: what alignment costs."""
        return max((abs(self.t - s) for s in self.stamps.values()), default=0.0)


@dataclass(frozen=True)
class Limits:
    """What a rig accepts: joint ranges (rad) by name, the wrist's workspace box (m), the torque cap (N.m)."""

    joints: dict[str, tuple[float, float]]
    workspace: tuple[tuple[float, float, float], tuple[float, float, float]]
    max_torque: float

    def to_dict(self) -> dict:
        return {
            "joints": {k: list(v) for k, v in self.joints.items()},
            "workspace": [list(c) for c in self.workspace],
            "max_torque": self.max_torque,
        }

    @classmethod
    def from_dict(cls, d: dict) -> Limits:
        return cls(
            {k: (float(a), float(b)) for k, (a, b) in d["joints"].items()},
            tuple(tuple(float(v) for v in c) for c in d["workspace"]),
            float(d["max_torque"]),
        )


def _numbers(value, n: int, what: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise CommandError(f"command {what}: expected {n} numbers, got {value!r}") from None
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise CommandError(f"command {what}: expected {n} finite numbers, got {value!r}")
    return arr


def check_command(cmd, limits: Limits) -> dict:
    """The command, checked and normalised; :class:`CommandError` names what is wrong."""
    if not isinstance(cmd, dict) or len(cmd) != 1:
        raise CommandError(f"a command is a one-key dict (wrist, preshape, close, open, outcome, reset), got {cmd!r}")
    ((kind, value),) = cmd.items()
    if kind == "wrist":
        pose = _numbers(value, 7, "wrist")
        lo, hi = np.asarray(limits.workspace[0]), np.asarray(limits.workspace[1])
        if np.any(pose[:3] < lo) or np.any(pose[:3] > hi):
            raise CommandError(
                f"command wrist: position {pose[:3].round(4).tolist()} m is outside the workspace "
                f"{lo.tolist()} .. {hi.tolist()}"
            )
        norm = np.linalg.norm(pose[3:])
        if not 0.5 < norm < 1.5:
            raise CommandError(f"command wrist: quaternion {pose[3:].tolist()} is not a rotation (norm {norm:.3g})")
        return {"wrist": [*pose[:3].tolist(), *(pose[3:] / norm).tolist()]}
    if kind == "preshape":
        angle = float(_numbers([value], 1, "preshape")[0])
        lo, hi = limits.joints.get("preshape", (-np.inf, np.inf))
        if not lo <= angle <= hi:
            raise CommandError(f"command preshape: {angle:g} rad is outside the joint's limits [{lo:g}, {hi:g}]")
        return {"preshape": angle}
    if kind == "close":
        if value is None:
            return {"close": None}
        torques = _numbers(value, N_FLEXION, "close")
        if np.any(torques < 0) or np.any(torques > limits.max_torque):
            raise CommandError(f"command close: torques {torques.tolist()} N.m outside [0, {limits.max_torque:g}]")
        return {"close": torques.tolist()}
    if kind == "open":
        return {"open": True}
    if kind == "outcome":
        if value not in ("lift", "staged", "tasks"):
            raise CommandError(f"command outcome: {value!r} is not 'lift', 'staged' or 'tasks'")
        return {"outcome": value}
    if kind == "reset":
        if not isinstance(value, dict):
            raise CommandError(f"command reset: expected a dict of scene options, got {value!r}")
        return {"reset": dict(value)}
    raise CommandError(f"unknown command {kind!r} (wrist, preshape, close, open, outcome, reset)")


class Rig(abc.ABC):
    """A rig the recording loop drives (see the module docstring)."""

    @abc.abstractmethod
    def connect(self) -> None: ...

    @abc.abstractmethod
    def disconnect(self) -> None: ...

    @abc.abstractmethod
    def describe(self) -> HandDescription: ...

    @abc.abstractmethod
    def limits(self) -> Limits: ...

    @abc.abstractmethod
    def read(self) -> RigFrame:
        """The latest frame (a simulated rig advances its world by one frame period first)."""

    @abc.abstractmethod
    def send(self, cmd: dict) -> dict:
        """Carry out one command (checked with :func:`check_command`); returns what it reports."""

    def drain(self) -> None:  # noqa: B027 - optional: a rig that reads live has nothing to forget
        """Forget frames taken before now (after a scene reset); a rig that reads live has none queued."""

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.disconnect()
