"""Grasp strategies of thesis 3.2.2 needed to record anything: spherical, side and top.

A strategy turns an object and a random generator into a :class:`GraspPlan`: where the wrist goes,
which way the palm faces (its z axis is the approach direction, pointing at the centre of mass),
the roll about it, and the preshape. The hand is placed so that the palm stands ``gap`` beyond
the object's surface along the approach: larger gaps leave only the fingertips on the object.

- ``spherical`` (levels 1-2): approach sampled uniformly on the unit sphere, random preshape.
- ``side`` (level 3, cylinders and bottles): approach 0-20 deg above the horizontal plane, parallel
  preshape (7th joint 0 deg), closing across the object's vertical axis.
- ``top`` (level 3): approach from above, ball preshape (7th joint 60 deg).
The box strategy, level-3 preshape ranges and the planner of 3.4.1 belong to the recipes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recorders.pybullet_rig.objects import ObjectSpec

PALM_TOP = 0.04  # palm surface above the wrist frame, along the palm normal (see assets/sdh.urdf)
PRESHAPES = {"parallel": 0.0, "ball": np.pi / 3, "opposed": np.pi / 2}


@dataclass(frozen=True)
class GraspPlan:
    strategy: str
    level: int
    approach: np.ndarray  # unit vector from the hand towards the object, world frame
    wrist_position: np.ndarray
    wrist_quaternion: np.ndarray  # (x, y, z, w)
    preshape: np.ndarray  # 7 joint angles: six flexion, then the preshape ("7th") joint


def _quat_from_matrix(m: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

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


def _plan(obj: ObjectSpec, vertices, approach, closing, preshape, strategy, level, rng, gap_range, lateral_m):
    rotation = palm_frame(approach, closing)
    gap = rng.uniform(*gap_range)
    reach = support(vertices, -approach)
    offset = rotation[:, :2] @ rng.normal(0.0, lateral_m, 2)  # off-centre placement, in the palm plane
    wrist = -approach * (reach + gap + PALM_TOP) + offset
    return GraspPlan(strategy, level, approach, wrist, _quat_from_matrix(rotation), preshape)


def _open_fingers(rng) -> np.ndarray:
    """Thesis 3.2.2: proximal joints in [-90, -70] deg (open wide), distal in [-10, 10] deg."""
    return np.deg2rad(np.concatenate([[rng.uniform(-90, -70), rng.uniform(-10, 10)] for _ in range(3)]))


def spherical(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, **kw) -> GraspPlan:
    u = rng.normal(size=3)
    approach = -u / np.linalg.norm(u)
    closing = rng.normal(size=3)
    angle = PRESHAPES[("parallel", "ball", "opposed")[rng.integers(3)]]
    return _plan(obj, vertices, approach, closing, np.append(_open_fingers(rng), angle), "spherical", 1, rng, **kw)


def side(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, **kw) -> GraspPlan:
    azimuth = rng.uniform(0, 2 * np.pi)
    elevation = np.deg2rad(rng.uniform(0, 20))  # the hand sits above the horizon, pointing down to the COM
    approach = -np.array([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])
    closing = np.cross([0.0, 0.0, 1.0], approach)  # fingers close horizontally, across the vertical axis
    return _plan(obj, vertices, approach, closing, np.append(_open_fingers(rng), PRESHAPES["parallel"]), "side", 3, rng, **kw)


def top(obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, **kw) -> GraspPlan:
    tilt = np.deg2rad(rng.uniform(0, 10))
    azimuth = rng.uniform(0, 2 * np.pi)
    approach = -np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
    roll = rng.uniform(0, 2 * np.pi)
    closing = np.array([np.cos(roll), np.sin(roll), 0.0])
    return _plan(obj, vertices, approach, closing, np.append(_open_fingers(rng), PRESHAPES["ball"]), "top", 3, rng, **kw)


STRATEGIES = {"spherical": spherical, "side": side, "top": top}


def plan_grasp(strategy: str, obj: ObjectSpec, vertices: np.ndarray, rng: np.random.Generator, *,
               gap_range=(0.0, 0.08), lateral_m: float = 0.015) -> GraspPlan:
    try:
        fn = STRATEGIES[strategy]
    except KeyError:
        raise KeyError(f"unknown strategy {strategy!r}; known: {', '.join(STRATEGIES)}") from None
    return fn(obj, vertices, rng, gap_range=gap_range, lateral_m=lateral_m)
