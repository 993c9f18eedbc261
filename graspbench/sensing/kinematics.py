"""Forward kinematics of a dataset's hand: where every texel is, in the wrist frame, at given joint angles.

The hand description a dataset stores names its URDF (``package://pkg/path``, a path relative to the
dataset root, or an absolute path); ``yourdfpy`` loads it and gives each pad link's transform from
the wrist (the URDF's base link), so features such as the 3-D pressure centroid (thesis table 5.1,
pG, pC, aNV) are computed from the data alone, without the rig that recorded it.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

import numpy as np

from graspbench.data.hand import HandDescription
from graspbench.errors import DatasetError
from graspbench.sensing.quaternions import rotate


def urdf_path(hand: HandDescription, root: str | Path | None = None) -> Path:
    """The file ``hand.urdf`` points at; a one-line error when there is none."""
    if not hand.urdf:
        raise DatasetError(f"hand {hand.name!r}: the dataset's hand description names no URDF, so no kinematics")
    if hand.urdf.startswith("package://"):
        package, _, rest = hand.urdf[len("package://") :].partition("/")
        spec = importlib.util.find_spec(package)
        if spec is None or not spec.submodule_search_locations:
            raise DatasetError(f"hand {hand.name!r}: URDF {hand.urdf}: package {package!r} is not installed")
        path = Path(next(iter(spec.submodule_search_locations))).joinpath(*rest.split("/"))
    else:
        path = Path(hand.urdf)
        if not path.is_absolute() and root is not None:
            path = Path(root) / path
    if not path.is_file():
        raise DatasetError(f"hand {hand.name!r}: URDF {hand.urdf}: no such file ({path})")
    return path


@lru_cache(maxsize=8)
def _load(path: str):
    import yourdfpy

    return yourdfpy.URDF.load(path, load_meshes=False, build_collision_scene_graph=False, load_collision_meshes=False)


def pad_transforms(hand: HandDescription, joints: np.ndarray, *, root=None) -> np.ndarray:
    """``(n, n_pads, 4, 4)``: each pad frame in the wrist frame, for ``joints`` ``(n, n_joints)``."""
    urdf = _load(str(urdf_path(hand, root)))
    actuated = set(urdf.actuated_joint_names)
    named = [(i, name) for i, name in enumerate(hand.joint_names) if name in actuated]
    offsets = []
    for pad in hand.pads:
        T = np.eye(4)
        q = np.asarray(pad.quaternion, float)
        T[:3, :3] = rotate(np.tile(q / np.linalg.norm(q), (3, 1)), np.eye(3)).T  # columns: the rotated axes
        T[:3, 3] = pad.position
        offsets.append(T)
    out = np.empty((len(joints), len(hand.pads), 4, 4))
    for e, q in enumerate(np.asarray(joints, float)):
        urdf.update_cfg({name: q[i] for i, name in named})
        for k, pad in enumerate(hand.pads):
            out[e, k] = urdf.get_transform(frame_to=pad.link, frame_from=urdf.base_link) @ offsets[k]
    return out


def texel_geometry(hand: HandDescription, joints: np.ndarray, *, root=None) -> tuple[np.ndarray, np.ndarray]:
    """Texel centres ``(n, n_texels, 3)`` and outward normals ``(n, n_texels, 3)`` in the wrist frame.

    Texels are in the order of the dataset's tactile columns: pad by pad, row-major.
    """
    T = pad_transforms(hand, joints, root=root)
    centres, normals = [], []
    for k, pad in enumerate(hand.pads):
        ys = (np.arange(pad.rows) - (pad.rows - 1) / 2) * pad.pitch_m
        xs = (np.arange(pad.cols) - (pad.cols - 1) / 2) * pad.pitch_m
        local = np.stack([np.tile(xs, pad.rows), np.repeat(ys, pad.cols), np.zeros(pad.size), np.ones(pad.size)])
        centres.append(np.einsum("nij,jt->nti", T[:, k, :3, :], local))
        normals.append(np.repeat(T[:, k, None, :3, 2], pad.size, axis=1))
    return np.concatenate(centres, axis=1), np.concatenate(normals, axis=1)


def joint_limits(hand: HandDescription, *, root=None) -> dict[str, tuple[float, float]]:
    """(lower, upper) in rad of each of the hand's joints, from its URDF (what a rig accepts)."""
    urdf = _load(str(urdf_path(hand, root)))
    out = {}
    for name in hand.joint_names:
        joint = urdf.joint_map.get(name)
        if joint is None or joint.limit is None:
            raise DatasetError(f"hand {hand.name!r}: URDF {hand.urdf}: joint {name!r} has no limits")
        out[name] = (float(joint.limit.lower), float(joint.limit.upper))
    return out
