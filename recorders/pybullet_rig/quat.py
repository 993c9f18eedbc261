"""Quaternion arithmetic in numpy, (x, y, z, w) like PyBullet.

Written out because scipy's ``Rotation`` costs tens of microseconds per call, which at every
simulation step was three times the physics itself.
"""

from __future__ import annotations

import numpy as np


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def conj(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (``(3,)`` or ``(n, 3)``) by ``q``."""
    return np.asarray(v) @ matrix(q).T


def angle(q: np.ndarray) -> float:
    """Rotation angle of ``q`` in radians, in [0, pi]."""
    return float(2 * np.arccos(np.clip(abs(q[3]) / np.linalg.norm(q), -1.0, 1.0)))


def from_axis_angle(axis: np.ndarray, theta: float) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.append(axis * np.sin(theta / 2), np.cos(theta / 2))


def slerp(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    d = float(a @ b)
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + s * (b - a)
    else:
        theta = np.arccos(d)
        q = (np.sin((1 - s) * theta) * a + np.sin(s * theta) * b) / np.sin(theta)
    return q / np.linalg.norm(q)
