"""Exploration around an initial grasp (thesis 4.3.1): grasps drawn from P(g_r | g_i) ∝ K_g(g_i, g_r).

The kernel of equation 4.6 is a product of an isotropic Gaussian on the hand position (bandwidth
``sigma_p_m``) and a pair of antipodal von Mises-Fisher densities on the hand orientation as a unit
quaternion (concentration ``kappa``; q and -q are one rotation). Sampling it is a Gaussian draw
plus ``scipy.stats.vonmises_fisher`` on S^3 with a random sign. For large ``kappa`` the rotation
between g_i and g_r has about ``2 / sqrt(kappa)`` rad of spread about each axis.

Grasps are object-relative (the wrist pose in the object's frame). The initial grasp g_i sits
around the middle of the object, palm ``gap_m`` off the surface, parallel preshape, fingers
closing horizontally across it. The object stands upright or lies on its side (turned so that the
initial grasp comes from above), turned by a random angle about the vertical: in simulation its
position does not matter, so "an arbitrary reachable pose" is an arbitrary orientation of these two.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import vonmises_fisher

from recorders.pybullet_rig.grasp_plan import PALM_TOP, palm_frame, support
from recorders.pybullet_rig.objects import ObjectSpec


@dataclass(frozen=True)
class InitialGrasp:
    position: np.ndarray  # wrist, object frame
    quaternion: np.ndarray  # wrist orientation, object frame (x, y, z, w)
    approach: np.ndarray  # unit, object frame


def initial_grasp(
    obj: ObjectSpec, vertices: np.ndarray, *, approach=None, height_m: float = 0.0, gap_m: float = 0.01
) -> InitialGrasp:
    """The object's g_i: horizontal approach (default: across the narrower horizontal width) at ``height_m``."""
    if approach is None:
        extents = np.ptp(vertices, axis=0)
        approach = (0.0, -1.0, 0.0) if extents[1] > extents[0] else (-1.0, 0.0, 0.0)
    a = np.asarray(approach, float) / np.linalg.norm(approach)
    closing = np.cross([0.0, 0.0, 1.0], a)
    at_height = vertices[np.abs(vertices[:, 2] - height_m) < 0.02]  # the object's surface around that height
    reach = support(at_height if len(at_height) else vertices, -a)
    position = np.array([0.0, 0.0, height_m]) - a * (reach + gap_m + PALM_TOP)
    return InitialGrasp(position, Rotation.from_matrix(palm_frame(a, closing)).as_quat(), a)


def sample_grasp(g_i: InitialGrasp, rng: np.random.Generator, *, sigma_p_m: float, kappa: float):
    """(position, quaternion) of one g_r ~ P(g_r | g_i), object frame."""
    position = g_i.position + rng.normal(0.0, sigma_p_m, 3)
    q = vonmises_fisher(g_i.quaternion, kappa).rvs(random_state=rng)[0]
    return position, q * (1.0 if rng.uniform() < 0.5 else -1.0)


def object_pose(g_i: InitialGrasp, rng: np.random.Generator, *, lying: bool) -> np.ndarray:
    """The object's orientation: standing, or lying with g_i from above; turned about the vertical."""
    turn = Rotation.from_euler("z", rng.uniform(0, 360), degrees=True)
    if not lying:
        return turn.as_quat()
    out = -g_i.approach  # from the object towards the hand: it is to point up
    axis = np.cross(out, [0.0, 0.0, 1.0])
    lie = Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.pi / 2)
    return (turn * lie).as_quat()
