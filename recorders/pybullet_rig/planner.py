"""A box-decomposition grasp planner in the spirit of BADGr (thesis 3.4.1, Huebner et al. 2008).

1. **Decompose**: the object's surface points get their minimum-volume oriented bounding box
   (``trimesh.bounds.oriented_bounds``); a box is split in two by a plane across one of its axes
   wherever the two halves' own boxes save at least ``min_gain`` of its volume, recursively up to
   ``max_depth`` (the best of ``cuts`` positions on each axis wins).
2. **Hypotheses**: on every face of every box that the rest of the object does not cover and that
   does not face the support (the table under the object, in the object's orientation), the hand
   stands ``standoff_m`` from the face centre along its normal, palm towards the face, with the
   parallel preshape (7th joint 0 deg), fingers closing across each face axis the hand can span.
3. **Execution** (in :func:`recorders.pybullet_rig.trial.run_trial`): the hand approaches along the
   normal until it touches the object, backs off ``back_off_m`` plus the hypothesis' offset (0 or one
   of the thesis' three offsets along the approach, ∆1-∆3), and closes.

The planner's analytic quality (epsilon-force, epsilon-torque, contact centroid, thesis 3.2.1) is
computed from the contacts of the executed grasp like every trial's, and kept next to the physical
outcome, as table 3.11 compares them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from recorders.pybullet_rig.objects import ObjectSpec

# The four orientations of table 3.11 (x, y, z, w): standing, lying on two sides, upside down.
ORIENTATIONS = {
    "standing": (0.0, 0.0, 0.0, 1.0),
    "lying_x": tuple(Rotation.from_euler("x", 90, degrees=True).as_quat()),
    "lying_y": tuple(Rotation.from_euler("y", 90, degrees=True).as_quat()),
    "upside_down": tuple(Rotation.from_euler("x", 180, degrees=True).as_quat()),
}


def orientation(name: str) -> tuple:
    """One of ``ORIENTATIONS`` by name, or ``"yaw<deg>"``: standing, turned about the vertical
    (thesis 5.2.2's 45 deg steps)."""
    if name in ORIENTATIONS:
        return ORIENTATIONS[name]
    if name.startswith("yaw"):
        return tuple(Rotation.from_euler("z", float(name[3:]), degrees=True).as_quat())
    raise KeyError(f"unknown object orientation {name!r}; known: {', '.join(ORIENTATIONS)}, yaw<degrees>")


@dataclass(frozen=True)
class Box:
    """An oriented box: ``rotation`` columns are its axes, ``extents`` its side lengths (object frame)."""

    centre: np.ndarray
    rotation: np.ndarray
    extents: np.ndarray

    @property
    def volume(self) -> float:
        return float(np.prod(self.extents))

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        local = (points - self.centre) @ self.rotation
        return np.all(np.abs(local) <= self.extents / 2 + margin, axis=1)


@dataclass(frozen=True)
class Hypothesis:
    """One planned grasp in the object frame: palm centre target, approach, closing direction."""

    box: int  # index of the box in the decomposition
    face: int  # 0-5: +x, -x, +y, -y, +z, -z of the box
    face_centre: np.ndarray
    approach: np.ndarray  # unit, towards the face (minus its outward normal)
    closing: np.ndarray  # unit, the direction the fingers close along


def minimum_box(points: np.ndarray) -> Box:
    to_origin, extents = trimesh.bounds.oriented_bounds(points)
    world = np.linalg.inv(to_origin)
    return Box(world[:3, 3].copy(), world[:3, :3].copy(), np.asarray(extents, float))


def decompose(
    points: np.ndarray, *, max_depth: int = 2, min_gain: float = 0.08, cuts: int = 19, min_points: int = 60
) -> list[Box]:
    """Boxes covering ``points``: the minimum box, split recursively where splitting saves volume."""
    box = minimum_box(points)
    if max_depth == 0 or len(points) < 2 * min_points:
        return [box]
    local = (points - box.centre) @ box.rotation
    best = None
    for axis in range(3):
        for f in np.linspace(0.1, 0.9, cuts):
            cut = (f - 0.5) * box.extents[axis]
            below, above = points[local[:, axis] <= cut], points[local[:, axis] > cut]
            if len(below) < min_points or len(above) < min_points:
                continue
            volume = minimum_box(below).volume + minimum_box(above).volume
            if best is None or volume < best[0]:
                best = (volume, below, above)
    if best is None or best[0] > (1 - min_gain) * box.volume:
        return [box]
    kw = dict(max_depth=max_depth - 1, min_gain=min_gain, cuts=cuts, min_points=min_points)
    return decompose(best[1], **kw) + decompose(best[2], **kw)


def surface_points(obj: ObjectSpec, n: int = 3000) -> np.ndarray:
    mesh = obj.mesh()
    sampled, _ = trimesh.sample.sample_surface(mesh, n, seed=0)
    return np.vstack([mesh.vertices, sampled])


def hypotheses(
    boxes: list[Box],
    points: np.ndarray,
    orientation,
    *,
    max_span_m: float = 0.12,
    cover_m: float = 0.004,
    support_cos: float = 0.7,
) -> list[Hypothesis]:
    """Grasps on the free faces of ``boxes``; ``orientation`` (x, y, z, w) turns the object in the world."""
    down_in_object = Rotation.from_quat(orientation).inv().apply([0.0, 0.0, -1.0])
    out = []
    for b, box in enumerate(boxes):
        for face in range(6):
            axis, sign = face // 2, (1.0 if face % 2 == 0 else -1.0)
            normal = sign * box.rotation[:, axis]
            if normal @ down_in_object > support_cos:
                continue  # faces the table
            centre = box.centre + normal * box.extents[axis] / 2
            # Covered: object surface in front of the face, within its outline (a neighbouring part).
            ahead = (points - centre) @ normal
            inplane = [j for j in range(3) if j != axis]
            within = np.all(np.abs((points - centre) @ box.rotation[:, inplane]) < box.extents[inplane] / 2, axis=1)
            if np.count_nonzero((ahead > cover_m) & within) > 5:
                continue
            for j in inplane:
                if box.extents[j] <= max_span_m:
                    out.append(Hypothesis(b, face, centre, -normal, box.rotation[:, j].copy()))
    return out


_CACHE: dict[tuple, tuple] = {}  # a worker plans each object once


def _planned(key: tuple, obj: ObjectSpec, orientations: tuple[str, ...], offsets: tuple[float, ...], seed: int):
    if key not in _CACHE:
        points = surface_points(obj)
        boxes = decompose(points)
        table = [(o, h, d) for o in orientations for h in hypotheses(boxes, points, orientation(o)) for d in offsets]
        order = np.random.default_rng([seed, *key[0].encode()]).permutation(len(table))  # fixed per object
        _CACHE[key] = boxes, [table[i] for i in order]
    return _CACHE[key]


def planned_grasps(
    obj: ObjectSpec, *, orientations=tuple(ORIENTATIONS), offsets=(0.0, 0.01, 0.02, 0.03), seed: int = 0
):
    """(boxes, [(orientation name, hypothesis, offset)]) for ``obj``, in a fixed shuffled order.

    Every hypothesis comes once per orientation and offset (0 and the three ∆); a recording walks
    this list round by round and starts over when it runs out (the thesis repeated grasps too).
    """
    orientations, offsets = tuple(orientations), tuple(offsets)
    key = (obj.name, obj.shape, obj.scale, obj.path, repr(sorted(obj.params.items())), orientations, offsets, seed)
    return _planned(key, obj, orientations, offsets, seed)
