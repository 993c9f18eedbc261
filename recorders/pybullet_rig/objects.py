"""The objects of the thesis as PyBullet bodies: primitives, revolved natural shapes, user files.

Every object is described by an :class:`ObjectSpec` (shape, size, scale, mass, friction, centre of
mass offset) and also exists as a ``trimesh`` mesh, which the strategies use for support distances
and the plots for drawing. Natural shapes (bottles, cups, cones) are built by revolving a profile
with ``trimesh.creation.revolve`` and collide through their convex hull, as PyBullet does for
meshes on free bodies.

Examples
--------
>>> spec = thesis_object("cylinder", scale=1.25)
>>> round(float(spec.extents()[2]), 3)
0.2
"""

from __future__ import annotations

import hashlib
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import trimesh

# Revolution profiles (radius, height) in metres, bottom to top, at scale 1.0.
_PROFILES = {
    "bottle": [(0.0, 0.0), (0.034, 0.0), (0.036, 0.01), (0.036, 0.14), (0.03, 0.17), (0.015, 0.2), (0.013, 0.24), (0.0, 0.24)],
    # Hamburger-sauce squeeze bottle: wide belly tapering to a cap.
    "sauce_bottle": [(0.0, 0.0), (0.03, 0.0), (0.04, 0.03), (0.042, 0.08), (0.036, 0.14), (0.02, 0.165), (0.012, 0.19), (0.0, 0.19)],
    "cone": [(0.0, 0.0), (0.045, 0.0), (0.02, 0.16), (0.0, 0.16)],
    "pitcher": [(0.0, 0.0), (0.045, 0.0), (0.05, 0.05), (0.048, 0.17), (0.04, 0.2), (0.0, 0.2)],
    "shampoo": [(0.0, 0.0), (0.03, 0.0), (0.032, 0.15), (0.018, 0.18), (0.011, 0.2), (0.0, 0.2)],
    "cup": [(0.0, 0.0), (0.03, 0.0), (0.04, 0.1), (0.0, 0.1)],
    "mug": [(0.0, 0.0), (0.04, 0.0), (0.04, 0.1), (0.0, 0.1)],
}
_PRIMITIVES = {
    "box": {"extents": (0.07, 0.1, 0.16)},  # a cereal-box-like cuboid the SDH can span
    "cylinder": {"radius": 0.035, "height": 0.16},
    "sphere": {"radius": 0.045},
}
# Masses at scale 1.0 (kg); mass grows with volume under scaling.
_MASSES = {"box": 0.35, "cylinder": 0.3, "sphere": 0.25, "bottle": 0.4, "sauce_bottle": 0.35, "cone": 0.2,
           "pitcher": 0.45, "shampoo": 0.3, "cup": 0.15, "mug": 0.3}

THESIS_SIMULATED = ("box", "cylinder", "sphere", "bottle", "sauce_bottle")  # thesis figure 3.4
THESIS_REAL_SHAPES = ("cone", "pitcher", "shampoo", "cup", "mug")
SCALES = (0.75, 1.0, 1.25)


@dataclass(frozen=True)
class ObjectSpec:
    """One object instance. ``shape`` is a primitive name, a profile name, ``"mesh"`` or ``"urdf"``."""

    name: str
    object_class: str
    shape: str
    scale: float = 1.0
    mass: float = 0.3
    friction: float = 0.8  # PyBullet multiplies it with the hand's (1.0)
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    params: dict = field(default_factory=dict)
    path: str | None = None  # for "mesh" and "urdf"

    @property
    def object_id(self) -> str:
        return f"{self.name}@{self.scale:.2f}"

    def mesh(self) -> trimesh.Trimesh:
        """The object's surface in its own frame (origin at the geometric centre), scaled."""
        s = self.scale
        if self.shape == "box":
            m = trimesh.creation.box(extents=np.asarray(self.params["extents"]) * s)
        elif self.shape == "cylinder":
            m = trimesh.creation.cylinder(radius=self.params["radius"] * s, height=self.params["height"] * s, sections=32)
        elif self.shape == "sphere":
            m = trimesh.creation.icosphere(subdivisions=3, radius=self.params["radius"] * s)
        elif self.shape in _PROFILES:
            profile = np.asarray(_PROFILES[self.shape]) * s
            m = trimesh.creation.revolve(profile, sections=32)
            m.apply_translation([0, 0, -profile[:, 1].max() / 2])
        elif self.shape == "mesh":
            m = trimesh.load(self.path, force="mesh")
            m.apply_scale(s)
            m.apply_translation(-m.bounding_box.centroid)
        else:
            raise ValueError(f"{self.name}: shape {self.shape!r} has no mesh (URDF objects are loaded as given)")
        return m

    def extents(self) -> np.ndarray:
        return self.mesh().bounding_box.extents


def thesis_object(name: str, scale: float = 1.0, **overrides) -> ObjectSpec:
    """An object of the thesis' sets by name (see ``THESIS_SIMULATED`` and ``THESIS_REAL_SHAPES``)."""
    if name in _PRIMITIVES:
        shape, params = name, dict(_PRIMITIVES[name])
    elif name in _PROFILES:
        shape, params = name, {}
    else:
        raise KeyError(f"unknown object {name!r}; known: {', '.join([*_PRIMITIVES, *_PROFILES])}")
    object_class = {"sauce_bottle": "bottle", "shampoo": "bottle", "mug": "cup"}.get(name, name)
    spec = ObjectSpec(name=name, object_class=object_class, shape=shape, scale=scale,
                      mass=_MASSES[name] * scale**3, params=params)
    return replace(spec, **overrides)


def file_object(path: str | Path, *, scale: float = 1.0, mass: float = 0.3, friction: float = 0.8,
                object_class: str = "user") -> ObjectSpec:
    """An object from a user's URDF or mesh file (OBJ, STL, PLY: anything trimesh reads)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such object file")
    shape = "urdf" if path.suffix.lower() == ".urdf" else "mesh"
    return ObjectSpec(name=path.stem, object_class=object_class, shape=shape, scale=scale, mass=mass,
                      friction=friction, path=str(path))


_MESH_DIR = Path(tempfile.gettempdir()) / "graspbench-meshes"


def _mesh_file(spec: ObjectSpec) -> str:
    key = hashlib.sha1(repr((spec.shape, spec.scale, sorted(spec.params.items()), spec.path)).encode()).hexdigest()[:16]
    path = _MESH_DIR / f"{spec.name}-{key}.obj"
    if not path.exists():
        _MESH_DIR.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{np.random.default_rng().integers(1 << 30)}.tmp")
        tmp.write_text(trimesh.exchange.obj.export_obj(spec.mesh()))
        tmp.replace(path)  # atomic: parallel workers may race here
    return str(path)


def create_body(p, client: int, spec: ObjectSpec, position, orientation) -> int:
    """Create ``spec`` in PyBullet with its centre of mass at ``position`` (plus ``com_offset``)."""
    if spec.shape == "urdf":
        body = p.loadURDF(spec.path, position, orientation, globalScaling=spec.scale, physicsClientId=client)
    else:
        s = spec.scale
        if spec.shape == "box":
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(np.asarray(spec.params["extents"]) * s / 2), physicsClientId=client)
        elif spec.shape == "cylinder":
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=spec.params["radius"] * s, height=spec.params["height"] * s, physicsClientId=client)
        elif spec.shape == "sphere":
            col = p.createCollisionShape(p.GEOM_SPHERE, radius=spec.params["radius"] * s, physicsClientId=client)
        else:
            col = p.createCollisionShape(p.GEOM_MESH, fileName=_mesh_file(spec), physicsClientId=client)
        body = p.createMultiBody(
            baseMass=spec.mass,
            baseCollisionShapeIndex=col,
            basePosition=position,
            baseOrientation=orientation,
            baseInertialFramePosition=list(spec.com_offset),
            physicsClientId=client,
        )
    p.changeDynamics(body, -1, lateralFriction=spec.friction, rollingFriction=0.0, spinningFriction=0.001,
                     physicsClientId=client)
    if spec.shape != "urdf":
        p.changeDynamics(body, -1, mass=spec.mass, physicsClientId=client)
    return body
