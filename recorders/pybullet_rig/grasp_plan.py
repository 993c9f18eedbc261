"""What a grasp plan is, and the palm-frame geometry every grasp strategy shares.

A :class:`GraspPlan` is where the wrist goes, with which preshape, along which approach; the
strategies (:mod:`recorders.pybullet_rig.strategies`), the planner and the exploration sampler
produce them, the trial (:mod:`recorders.pybullet_rig.trial`) executes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

PALM_TOP = 0.04  # palm surface above the wrist frame, along the palm normal (see assets/sdh.urdf)


@dataclass(frozen=True)
class GraspPlan:
    strategy: str
    level: int
    approach: np.ndarray  # unit vector from the hand towards the object, world frame
    wrist_position: np.ndarray
    wrist_quaternion: np.ndarray  # (x, y, z, w)
    preshape: np.ndarray  # 7 joint angles: six flexion, then the preshape ("7th") joint
    object_orientation: tuple = (0.0, 0.0, 0.0, 1.0)  # (x, y, z, w) of the object about its centre
    approach_until_contact: bool = False  # planner: move in along the approach until touching, then back off
    back_off_m: float = 0.0  # how far to back off after the contact


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    return Rotation.from_matrix(m).as_quat()


def palm_frame(approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """Rotation whose z is ``approach`` and whose x is ``closing`` made orthogonal to it."""
    z = approach / np.linalg.norm(approach)
    x = closing - z * (closing @ z)
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def support(mesh_vertices: np.ndarray, direction: np.ndarray) -> float:
    """How far the object reaches from its centre along ``direction``."""
    return float(np.max(mesh_vertices @ direction))
