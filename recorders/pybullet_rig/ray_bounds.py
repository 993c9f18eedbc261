"""Which texel rays can reach the grasped object: a conservative bound that spares ``rayTestBatch`` work.

Bullet tests a ray against a convex shape by a GJK cast whether or not the ray comes near it, a
few microseconds per ray, and most rays of a touching pad miss (a pad across a box edge, around a
sphere or a bottle neck). A ray whose segment stays outside the object's bounding volume, grown
by :data:`MARGIN`, cannot hit the object, so the rig casts only the others and counts the rest as
misses: the tactile frames are the same bit for bit (``tests/recorders`` compares them with and
without the bound). The volume is the collision shape's box (its local bounds), intersected with a
bounding cylinder about the shape's z axis (cylinders, revolved bottles) or a bounding sphere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recorders.pybullet_rig import quat

MARGIN = 0.002  # m; far above Bullet's ray tolerance and a step's worth of object motion


@dataclass(frozen=True)
class RayBound:
    """The object's bounding volume in its collision frame, placed relative to the body's base frame."""

    offset: np.ndarray  # collision-frame origin in the base (inertial) frame
    rotation: np.ndarray  # collision-frame axes in the base frame (columns)
    low: np.ndarray
    high: np.ndarray
    radial: float | None = None  # bound on the distance from the collision frame's z axis
    radius: float | None = None  # bound on the distance from its origin

    def candidates(self, starts: np.ndarray, ends: np.ndarray, base_position, base_orientation) -> np.ndarray:
        """Mask of the segments ``starts[i] -> ends[i]`` (world, ``(n, 3)``) that may touch the object."""
        base = quat.matrix(np.asarray(base_orientation))
        to_local = base @ self.rotation  # collision axes in the world
        origin = np.asarray(base_position) + base @ self.offset
        s = (starts - origin) @ to_local
        d = (ends - origin) @ to_local - s
        low, high = self.low - MARGIN, self.high + MARGIN
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (low - s) / d, (high - s) / d
        parallel = d == 0
        inside = (s >= low) & (s <= high)
        enter = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2)).max(axis=1)
        leave = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2)).min(axis=1)
        mask = np.maximum(enter, 0.0) <= np.minimum(leave, 1.0)
        if self.radial is not None:
            mask &= _segment_distance(s[:, :2], d[:, :2]) <= self.radial + MARGIN
        if self.radius is not None:
            mask &= _segment_distance(s, d) <= self.radius + MARGIN
        return mask


def _segment_distance(s: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Distance from the origin to each segment ``s + t d``, t in [0, 1]."""
    dd = np.einsum("ij,ij->i", d, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(dd > 0, np.clip(-np.einsum("ij,ij->i", s, d) / dd, 0.0, 1.0), 0.0)
    return np.linalg.norm(s + t[:, None] * d, axis=1)


def object_bound(p, client: int, body: int) -> RayBound | None:
    """The bound of a one-shape body (the rig's primitives and meshes); None (cast every ray) otherwise."""
    if p.getNumJoints(body, physicsClientId=client) > 0:
        return None
    shapes = p.getCollisionShapeData(body, -1, physicsClientId=client)
    if len(shapes) != 1:
        return None
    _, _, geometry, dims, _, local_position, local_orientation = shapes[0]
    dims = np.asarray(dims, float)
    radial = radius = None
    if geometry == p.GEOM_BOX:
        high = dims / 2
    elif geometry == p.GEOM_SPHERE:
        radius = dims[0]
        high = np.full(3, radius)
    elif geometry == p.GEOM_CYLINDER:
        radial = dims[1]
        high = np.array([radial, radial, dims[0] / 2])
    elif geometry == p.GEOM_MESH and np.allclose(dims, 1.0):
        vertices = np.asarray(p.getMeshData(body, -1, physicsClientId=client)[1], float)
        if not len(vertices):
            return None
        # getMeshData gives the vertices in the base (inertial) frame, collision offset applied
        # (checked with an offset centre of mass in tests/recorders): no further placement
        return RayBound(
            np.zeros(3),
            np.eye(3),
            vertices.min(axis=0),
            vertices.max(axis=0),
            radial=float(np.linalg.norm(vertices[:, :2], axis=1).max()),
        )
    else:
        return None
    return RayBound(
        np.asarray(local_position, float),
        quat.matrix(np.asarray(local_orientation, float)),
        -high,
        high,
        radial=radial,
        radius=radius,
    )
