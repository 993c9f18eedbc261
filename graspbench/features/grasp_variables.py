"""The grasp variables of thesis table 5.1 (object O, action A, haptic H), each a block of columns.

=====  =====  =======  ===========  ====================================================================
name   group  before?  modalities   what
=====  =====  =======  ===========  ====================================================================
obcl   O      yes      object       object class (categorical)
size   O      yes      object       object scale (the thesis' 3-D size; datasets store the scale only)
dir    A      yes      pose         hand orientation in the object frame, unit quaternion (w >= 0)
npos   A      yes      pose         grasp position in the object frame on the unit sphere
rad    A      yes      pose         distance of the grasp position from the object centre (m)
fcon   A      no       joints       final hand configuration (joint angles)
iG     H      no       tactile      local pressure distribution per pad: 5 normalised central moments
iC     H      no       tactile      local pressure centroid per pad (2)
pG     H      no       tactile,     3-D pressure distribution over all pads in the wrist frame (the six
                       joints       entries of its covariance), through forward kinematics
pC     H      no       tactile,     3-D pressure centroid in the wrist frame
                       joints
aNV    H      no       tactile,     average texel normal weighted by the normalised pressure (3)
                       joints
=====  =====  =======  ===========  ====================================================================

"before?" says whether the variable is known before the grasp is executed (the thesis' simulated
O and A1-A3) or only after the fingers close (A4 and H): a partial-observation query uses only
the first kind. The object's convexity (cvex) is not computed: datasets carry the object's class
and scale, not its shape. The rig holds the wrist still while the fingers close, so the final
frame's object-relative hand pose is the planned one up to how far the fingers pushed the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbench.data import schema
from graspbench.features.moments import central_moments
from graspbench.features.pose import relative_pose


@dataclass(frozen=True)
class GraspVariable:
    name: str
    group: str  # "O", "A" or "H"
    before_execution: bool
    modalities: frozenset[str]
    categorical: bool = False


VARIABLES = {
    v.name: v
    for v in (
        GraspVariable("obcl", "O", True, frozenset({"object"}), categorical=True),
        GraspVariable("size", "O", True, frozenset({"object"})),
        GraspVariable("dir", "A", True, frozenset({"pose"})),
        GraspVariable("npos", "A", True, frozenset({"pose"})),
        GraspVariable("rad", "A", True, frozenset({"pose"})),
        GraspVariable("fcon", "A", False, frozenset({"joints"})),
        GraspVariable("iG", "H", False, frozenset({"tactile"})),
        GraspVariable("iC", "H", False, frozenset({"tactile"})),
        GraspVariable("pG", "H", False, frozenset({"tactile", "joints"})),
        GraspVariable("pC", "H", False, frozenset({"tactile", "joints"})),
        GraspVariable("aNV", "H", False, frozenset({"tactile", "joints"})),
    )
}


def grasp_variables(X, names) -> dict[str, np.ndarray]:
    """``{name: (n, d) array}`` (object names for ``obcl``) for the episodes of view ``X``.

    Computed once per dataset and kept with its columns when ``X`` is a graspbench view (every
    fold of an evaluation reads the same rows); any object with the same reading methods works.
    """
    unknown = [n for n in names if n not in VARIABLES]
    if unknown:
        raise KeyError(f"no grasp variable {unknown[0]!r}; known: {', '.join(VARIABLES)}")
    out: dict[str, np.ndarray] = {}
    for block, members in _BLOCKS.items():
        wanted = [n for n in members if n in names]
        if not wanted:
            continue
        needs = frozenset().union(*(VARIABLES[n].modalities for n in members))
        if hasattr(X, "memoised"):
            values = X.memoised(("grasp_variables", block), _COMPUTE[block], needs=needs)
        else:
            values = _COMPUTE[block](X)
        start = 0
        for name, width in zip(members, _widths(block, X)):
            if name in wanted:
                out[name] = values[:, start : start + width] if values.ndim == 2 else values
            start += width
    return {n: out[n] for n in names}


def _pose_block(X) -> np.ndarray:
    frames = X.final_frames([schema.WRIST_POSE, schema.OBJECT_POSE])
    rel = relative_pose(frames[schema.WRIST_POSE].astype(float), frames[schema.OBJECT_POSE].astype(float))
    radius = np.linalg.norm(rel[:, :3], axis=1, keepdims=True)
    return np.concatenate([rel[:, 3:], rel[:, :3] / np.where(radius > 0, radius, 1.0), radius], axis=1)


def _moment_block(X) -> np.ndarray:
    hand = X.hand
    images = X.final_frames([schema.tactile_key(p) for p in hand.pad_names])
    moments = [central_moments(images[schema.tactile_key(p.name)].reshape(-1, *p.shape)) for p in hand.pads]
    return np.concatenate(moments + [m[:, :2] for m in moments], axis=1)


def _spatial_block(X) -> np.ndarray:
    parts = spatial_pressure(X)
    return np.concatenate([parts["pG"], parts["pC"], parts["aNV"]], axis=1)


_BLOCKS = {
    "obcl": ("obcl",),
    "size": ("size",),
    "pose": ("dir", "npos", "rad"),
    "fcon": ("fcon",),
    "moments": ("iG", "iC"),
    "spatial": ("pG", "pC", "aNV"),
}
_COMPUTE = {
    "obcl": lambda X: np.asarray(X.episode_field("object_class")).astype(str),
    "size": lambda X: np.asarray(X.episode_field("object_scale"), float).reshape(-1, 1),
    "pose": _pose_block,
    "fcon": lambda X: X.final_frame(schema.STATE).astype(float),
    "moments": _moment_block,
    "spatial": _spatial_block,
}


def _widths(block: str, X) -> tuple[int, ...]:
    pads = len(X.hand.pads)
    return {
        "obcl": (1,),
        "size": (1,),
        "pose": (4, 3, 1),
        "fcon": (X.hand.n_joints,),
        "moments": (5 * pads, 2 * pads),
        "spatial": (6, 3, 3),
    }[block]


def spatial_pressure(X) -> dict[str, np.ndarray]:
    """pG (6: xx, yy, zz, xy, xz, yz), pC (3) and aNV (3) in the wrist frame; zeros without pressure."""
    from graspbench.sensing.kinematics import texel_geometry

    hand = X.hand
    images = X.final_frames([schema.tactile_key(p) for p in hand.pad_names] + [schema.STATE])
    joints = images.pop(schema.STATE).astype(float)
    pressure = np.concatenate(
        [images[schema.tactile_key(p)].reshape(len(joints), -1).astype(float) for p in hand.pad_names], axis=1
    )
    centres, normals = texel_geometry(hand, joints, root=getattr(X, "root", None))
    total = pressure.sum(axis=1, keepdims=True)
    w = pressure / np.where(total > 0, total, 1.0)  # the thesis' tau_i, summing to 1
    centroid = np.einsum("nt,nti->ni", w, centres)
    spread = centres - centroid[:, None, :]
    cov = np.einsum("nt,nti,ntj->nij", w, spread, spread)
    i, j = np.array([0, 1, 2, 0, 0, 1]), np.array([0, 1, 2, 1, 2, 2])
    return {"pG": cov[:, i, j], "pC": centroid, "aNV": np.einsum("nt,nti->ni", w, normals)}
