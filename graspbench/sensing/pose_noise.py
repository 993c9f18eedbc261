"""Test-time pose noise (thesis 4.3.4): the object pose estimate of every episode moved and turned.

Each episode's tracked object pose is displaced by exactly ``position_mm`` in a random direction
and rotated by exactly ``angle_deg`` about a random axis, the same for all its frames (a wrong pose
estimate, not jitter). The draw depends only on ``(seed, episode_index)``, so every predictor is
scored on the same noisy poses. The object-relative hand pose the features derive moves with it.

Examples
--------
>>> import numpy as np
>>> q = axis_angle_quaternion(np.array([[0.0, 0.0, 1.0]]), np.array([np.pi]))
>>> q.round(6).tolist()
[[0.0, 0.0, 1.0, 0.0]]
"""

from __future__ import annotations

import numpy as np

from graspbench.data import schema
from graspbench.data.dataset import GraspDataset
from graspbench.sensing.quaternions import qmul


def axis_angle_quaternion(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``(n, 4)`` unit quaternions (x, y, z, w) of rotations by ``angle`` about unit ``axis``."""
    half = np.asarray(angle, float)[:, None] / 2
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=1)


def _unit(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def with_pose_noise(view: GraspDataset, position_mm: float, angle_deg: float, *, seed: int = 0) -> GraspDataset:
    """The same episodes with a perturbed ``observation.object_pose`` (see the module docstring)."""
    store = view._store
    pose = store.column(schema.OBJECT_POSE).astype(np.float64, copy=True)
    episodes = view.episode_index
    offsets = np.empty((len(episodes), 3))
    turns = np.empty((len(episodes), 4))
    for i, e in enumerate(episodes):
        rng = np.random.default_rng([seed, int(e)])
        offsets[i] = _unit(rng, 1)[0] * position_mm / 1000
        turns[i] = axis_angle_quaternion(_unit(rng, 1), np.array([np.deg2rad(angle_deg)]))[0]
    starts, stops = store.offsets[view._pos], store.offsets[view._pos + 1]
    frames = np.concatenate([np.arange(a, b) for a, b in zip(starts, stops)])
    per_frame = np.repeat(np.arange(len(episodes)), stops - starts)
    pose[frames, :3] += offsets[per_frame]
    pose[frames, 3:] = qmul(turns[per_frame], pose[frames, 3:])
    noisy = store.derive({schema.OBJECT_POSE: pose.astype(np.float32)})  # features of the clean poses do not hold
    return GraspDataset(noisy, view._pos, view.modalities)
