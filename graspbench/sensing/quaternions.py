"""Row-wise quaternion arithmetic in the datasets' (x, y, z, w) convention, vectorised over episodes.

Written out rather than through ``scipy.spatial.transform.Rotation``: these run once per feature
extraction on arrays of every episode, where building ``Rotation`` objects costs more than the
arithmetic (and the per-grasp latency targets of ``benchmarks/predict_latency.py`` count it).

Examples
--------
>>> import numpy as np
>>> quarter = np.array([[0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]])  # 90 degrees about z
>>> np.round(rotate(quarter, np.array([[1.0, 0, 0]])), 6).tolist()
[[0.0, 1.0, 0.0]]
"""

from __future__ import annotations

import numpy as np


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of rows of unit quaternions ``(n, 4)`` in (x, y, z, w) order."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=1,
    )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # np.cross costs tens of microseconds of axis bookkeeping per call; this is the same product.
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` ``(n, 3)`` rotated by unit quaternions ``q`` ``(n, 4)`` (x, y, z, w), row by row."""
    u, w = q[:, :3], q[:, 3:4]
    t = 2 * _cross(u, v)
    return v + w * t + _cross(u, t)
