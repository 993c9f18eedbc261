"""A rig that replays the episodes of a recorded graspbench dataset: no physics, real readings.

:class:`ReplayRig` implements :class:`~recorders.rig.Rig` over a dataset on disk. Its hand is the
dataset's hand description. Until the hand is closed it streams the current episode's first frame
with the wrist where the last command put it; ``{"close": ...}`` plays the episode's recorded frames
one per :meth:`~ReplayRig.read` (from first contact to the steady grasp, as every graspbench
episode is stored), then holds the last one; ``{"outcome": ...}`` reports the episode's recorded
stage; ``{"reset": {"object": id}}`` moves on to the next episode of that object. The clock
advances one period of ``hz`` per read.

What it is for: the network rig (:mod:`recorders.net`) and teleoperation (:mod:`recorders.teleop`)
driven end to end where the PyBullet rig is not installed (the Python 3.12 environment; README,
"Two environments"), and a recording pipeline checked against readings known in advance. It is
not a simulator: commands other than close, open and reset move nothing but the reported wrist.

Examples
--------
>>> rig = ReplayRig("my-grasps/")  # doctest: +SKIP
>>> with rig: rig.send({"close": None}); frame = rig.read()  # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbench.data import schema
from graspbench.data.hand import HandDescription
from recorders.rig import CommandError, Limits, Rig, RigFrame, check_command


class ReplayRig(Rig):
    """Replays a dataset's episodes through the rig interface (see the module docstring)."""

    rig_name = "replay"

    def __init__(self, dataset: str | Path, *, hz: float = 100.0):
        import graspbench

        self.dataset = graspbench.load(dataset)
        if len(self.dataset) == 0:
            raise CommandError(f"{dataset}: no episode to replay")
        self.hz = float(hz)
        self.episodes = self.dataset.episodes
        self._connected = False
        self._limits: Limits | None = None
        self._columns: dict[str, list[np.ndarray]] | None = None
        self.episode = -1

    # --- Rig -------------------------------------------------------------------------------------
    def connect(self) -> None:
        if self._columns is None:
            hand = self.describe()
            keys = [schema.tactile_key(p) for p in hand.pad_names] + [schema.STATE, schema.WRIST_POSE]
            keys.append(schema.OBJECT_POSE)
            self._columns = {key: self.dataset.sequence(key).split() for key in keys}
        self._connected = True
        self._start(0)

    def disconnect(self) -> None:
        self._connected = False

    def describe(self) -> HandDescription:
        return self.dataset.hand

    def limits(self) -> Limits:
        """The joint limits of the hand's URDF; for a hand without one, the range its recordings span."""
        from graspbench.errors import DatasetError
        from graspbench.sensing.kinematics import joint_limits

        if self._limits is None:
            hand = self.describe()
            try:
                joints = joint_limits(hand, root=self.dataset.root)
            except DatasetError:
                state = self.dataset.sequence(schema.STATE).values
                joints = {n: (float(lo), float(hi)) for n, lo, hi in zip(hand.joint_names, state.min(0), state.max(0))}
            self._limits = Limits(joints=joints, workspace=((-0.5, -0.5, -0.2), (0.5, 0.5, 0.6)), max_torque=2.0)
        return self._limits

    def read(self) -> RigFrame:
        if not self._connected:
            raise CommandError("the replay rig is not connected")
        n = len(self._columns[schema.STATE][self.episode])
        i = min(self.cursor, n - 1) if self.playing else 0
        if self.playing:
            self.cursor += 1
        self.seq += 1
        self.time += 1.0 / self.hz
        hand = self.describe()
        tactile = {
            p.name: np.asarray(self._columns[schema.tactile_key(p.name)][self.episode][i], np.float32).reshape(p.shape)
            for p in hand.pads
        }
        wrist = self._columns[schema.WRIST_POSE][self.episode][i] if self.playing else self.wrist
        return RigFrame(
            seq=self.seq,
            t=self.time,
            tactile=tactile,
            joints=np.asarray(self._columns[schema.STATE][self.episode][i], float),
            wrist_pose=np.asarray(wrist, float),
            object_pose=np.asarray(self._columns[schema.OBJECT_POSE][self.episode][i], float),
            stamps=dict.fromkeys(("tactile", "joints", "wrist", "object"), self.time),
        )

    def send(self, cmd: dict) -> dict:
        cmd = check_command(cmd, self.limits())
        ((kind, value),) = cmd.items()
        if kind == "wrist":
            self.wrist = np.asarray(value, float)
        elif kind == "close":
            self.playing, self.cursor = True, 0
        elif kind == "open":
            self.playing = False
        elif kind == "outcome":
            row = self.episodes.iloc[self.episode]
            return {"stage": str(row["stage"]), "label": str(row["label"])}
        elif kind == "reset":
            wanted = (value or {}).get("object")
            self._start(self._next(wanted))
        return {}

    # --- the episodes ------------------------------------------------------------------------------
    def _next(self, object_id: str | None) -> int:
        """The episode after the current one, of ``object_id`` if given."""
        ids = self.episodes["object_id"].astype(str).to_numpy()
        order = [(self.episode + k) % len(ids) for k in range(1, len(ids) + 1)]
        for i in order:
            if object_id is None or ids[i] == object_id:
                return i
        raise CommandError(f"command reset: no episode of object {object_id!r} to replay")

    def _start(self, episode: int) -> None:
        self.episode, self.playing, self.cursor = episode, False, 0
        self.seq, self.time = 0, 0.0
        self.wrist = np.asarray(self._columns[schema.WRIST_POSE][episode][0], float)
