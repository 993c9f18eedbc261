"""Analytic grasp quality of thesis 3.2.1, from the contacts at steady state.

- epsilon_force, epsilon_torque: radius of the largest origin-centred ball inside the convex hull
  of the contact wrenches, computed in force space and torque space separately (the thesis' way
  round choosing lambda), with every friction cone discretised into ``cone_edges`` unit forces.
- epsilon_cmc: distance between the centroid of the contacts and the object's centre of mass.

A grasp is analytically stable when all three are within thresholds (parameters; the thesis set
them experimentally; the thresholds live in :mod:`graspbench.data.analytic`, so the core can read
the label from a recording).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def _ball_radius(points: np.ndarray) -> float:
    """Largest origin-centred ball inside conv(points); 0 when the origin is outside or degenerate."""
    if len(points) < 4:
        return 0.0
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return 0.0
    # equations: n.x + d <= 0 inside, |n| = 1, so the origin's distance to a facet is -d.
    return float(max(0.0, np.min(-hull.equations[:, -1])))


def friction_cone(normal: np.ndarray, mu: float, edges: int) -> np.ndarray:
    """``edges`` unit-normal-force vectors on the boundary of the friction cone about ``normal``."""
    n = normal / np.linalg.norm(normal)
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2 * np.pi * np.arange(edges) / edges
    return n + mu * (np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2)


def grasp_quality(
    points: np.ndarray, normals: np.ndarray, com: np.ndarray, mu: float, *, cone_edges: int = 8
) -> np.ndarray:
    """``(epsilon_force, epsilon_torque, epsilon_cmc)`` of contacts on an object.

    ``normals`` point into the object (the direction the hand pushes).
    """
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    if len(points) == 0:
        return np.array([0.0, 0.0, np.inf])
    forces = np.concatenate([friction_cone(n, mu, cone_edges) for n in normals])
    arms = np.repeat(points - com, cone_edges, axis=0)
    torques = np.cross(arms, forces)
    cmc = float(np.linalg.norm(points.mean(axis=0) - com))
    return np.array([_ball_radius(forces), _ball_radius(torques), cmc])
