"""The objects of the thesis as PyBullet bodies: primitives, revolved natural shapes, user files.

Every object is described by an :class:`ObjectSpec` (shape, size, scale, mass, friction, centre of
mass offset) and also exists as a ``trimesh`` mesh, which the strategies and the planner use for
support distances and box decomposition, and the plots for drawing. Natural shapes (bottles, cups,
cones) are built by revolving a profile with ``trimesh.creation.revolve`` (the oval bottle is a
revolved body squashed across; the spray bottle carries an off-axis trigger head) and collide
through their convex hull, as PyBullet does for meshes on free bodies.

The sets: ``THESIS_SIMULATED`` (figure 3.4), ``THESIS_REAL_SET`` (the nine objects of figure 3.7),
``THESIS_PLANNER`` (the five of figure 3.9), ``THESIS_POSE`` (the four of figure 4.1). Deformable
objects (the deformable cylinder, the cylindrical bottle) are rigid bodies with a soft contact
(``contact_stiffness``, N/m): PyBullet's soft bodies cannot carry the fixture constraint and the
tactile rays this rig needs, so the give of a squeezed bottle is modelled by the contact alone.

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
    "bottle": [
        (0.0, 0.0),
        (0.034, 0.0),
        (0.036, 0.01),
        (0.036, 0.14),
        (0.03, 0.17),
        (0.015, 0.2),
        (0.013, 0.24),
        (0.0, 0.24),
    ],
    # Hamburger-sauce squeeze bottle: wide belly tapering to a cap.
    "sauce_bottle": [
        (0.0, 0.0),
        (0.03, 0.0),
        (0.04, 0.03),
        (0.042, 0.08),
        (0.036, 0.14),
        (0.02, 0.165),
        (0.012, 0.19),
        (0.0, 0.19),
    ],
    "cone": [(0.0, 0.0), (0.045, 0.0), (0.02, 0.16), (0.0, 0.16)],
    "pitcher": [(0.0, 0.0), (0.045, 0.0), (0.05, 0.05), (0.048, 0.17), (0.04, 0.2), (0.0, 0.2)],
    "shampoo": [(0.0, 0.0), (0.03, 0.0), (0.032, 0.15), (0.018, 0.18), (0.011, 0.2), (0.0, 0.2)],
    "cup": [(0.0, 0.0), (0.03, 0.0), (0.04, 0.1), (0.0, 0.1)],
    "mug": [(0.0, 0.0), (0.04, 0.0), (0.04, 0.1), (0.0, 0.1)],
    # Figure 3.7's real set.
    "orange_bottle": [
        (0.0, 0.0),
        (0.033, 0.0),
        (0.035, 0.02),
        (0.035, 0.12),
        (0.025, 0.16),
        (0.014, 0.19),
        (0.0, 0.19),
    ],
    "blue_bottle": [(0.0, 0.0), (0.03, 0.0), (0.03, 0.15), (0.02, 0.19), (0.012, 0.22), (0.0, 0.22)],
    "white_bottle": [(0.0, 0.0), (0.038, 0.0), (0.04, 0.05), (0.036, 0.13), (0.016, 0.17), (0.0, 0.17)],
    # Figure 3.9's planner set: a small heavy salt bottle, a tall soft pink bottle, two cups.
    "salt_bottle": [(0.0, 0.0), (0.026, 0.0), (0.028, 0.08), (0.02, 0.1), (0.0, 0.11)],
    "pink_bottle": [(0.0, 0.0), (0.032, 0.0), (0.034, 0.16), (0.02, 0.2), (0.012, 0.23), (0.0, 0.23)],
    "white_cup": [(0.0, 0.0), (0.027, 0.0), (0.036, 0.09), (0.0, 0.09)],
    "green_cup": [(0.0, 0.0), (0.032, 0.0), (0.04, 0.11), (0.0, 0.11)],
    # Figure 4.1's pose set (the box is the cuboid primitive); the oval bottle is squashed by _SQUASH.
    "oval_bottle": [(0.0, 0.0), (0.045, 0.0), (0.048, 0.03), (0.048, 0.17), (0.03, 0.2), (0.014, 0.23), (0.0, 0.23)],
    "cylindrical_bottle": [(0.0, 0.0), (0.034, 0.0), (0.035, 0.18), (0.02, 0.21), (0.012, 0.235), (0.0, 0.235)],
    "spray_bottle": [(0.0, 0.0), (0.04, 0.0), (0.042, 0.04), (0.036, 0.16), (0.018, 0.19), (0.014, 0.22), (0.0, 0.22)],
}
_SQUASH = {"oval_bottle": 0.6}  # y scale of the revolved body: an oval cross-section
# The spray bottle's trigger head: a box (extents, centre) at scale 1, off the revolution axis.
_HEADS = {"spray_bottle": ((0.06, 0.03, 0.04), (0.02, 0.0, 0.24))}
_PRIMITIVES = {
    "box": {"extents": (0.07, 0.1, 0.16)},  # a cereal-box-like cuboid the SDH can span
    "cylinder": {"radius": 0.035, "height": 0.16},
    "sphere": {"radius": 0.045},
    "deformable_cylinder": {"radius": 0.035, "height": 0.16, "contact_stiffness": 3000.0},
}
_PRIMITIVE_SHAPE = {"deformable_cylinder": "cylinder"}
_SOFT = {"cylindrical_bottle": 4000.0, "pink_bottle": 6000.0}  # contact stiffness, N/m (see the docstring)
# Masses at scale 1.0 (kg); mass grows with volume under scaling.
_MASSES = {
    "box": 0.35,
    "cylinder": 0.3,
    "sphere": 0.25,
    "bottle": 0.4,
    "sauce_bottle": 0.35,
    "cone": 0.2,
    "pitcher": 0.45,
    "shampoo": 0.3,
    "cup": 0.15,
    "mug": 0.3,
    "deformable_cylinder": 0.2,
    "orange_bottle": 0.35,
    "blue_bottle": 0.3,
    "white_bottle": 0.35,
    "salt_bottle": 0.35,
    "pink_bottle": 0.4,
    "white_cup": 0.08,
    "green_cup": 0.12,
    "oval_bottle": 0.45,
    "cylindrical_bottle": 0.35,
    "spray_bottle": 0.45,
}
_CLASSES = {
    "sauce_bottle": "bottle",
    "shampoo": "bottle",
    "mug": "cup",
    "deformable_cylinder": "cylinder",
    "orange_bottle": "bottle",
    "blue_bottle": "bottle",
    "white_bottle": "bottle",
    "salt_bottle": "bottle",
    "pink_bottle": "bottle",
    "white_cup": "cup",
    "green_cup": "cup",
    "oval_bottle": "bottle",
    "cylindrical_bottle": "bottle",
    "spray_bottle": "bottle",
}

THESIS_SIMULATED = ("box", "cylinder", "sphere", "bottle", "sauce_bottle")  # thesis figure 3.4
THESIS_REAL_SHAPES = ("cone", "pitcher", "shampoo", "cup", "mug")
THESIS_REAL_SET = (
    "box",
    "cylinder",
    "cone",
    "orange_bottle",
    "pitcher",
    "shampoo",
    "deformable_cylinder",
    "blue_bottle",
    "white_bottle",
)  # thesis figure 3.7
THESIS_PLANNER = ("spray_bottle", "pink_bottle", "salt_bottle", "white_cup", "green_cup")  # thesis figure 3.9
THESIS_POSE = ("box", "oval_bottle", "cylindrical_bottle", "spray_bottle")  # thesis figure 4.1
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
            m = trimesh.creation.cylinder(
                radius=self.params["radius"] * s, height=self.params["height"] * s, sections=32
            )
        elif self.shape == "sphere":
            m = trimesh.creation.icosphere(subdivisions=3, radius=self.params["radius"] * s)
        elif self.shape in _PROFILES:
            profile = np.asarray(_PROFILES[self.shape]) * s
            m = trimesh.creation.revolve(profile, sections=32)
            if self.shape in _SQUASH:
                m.apply_scale([1.0, _SQUASH[self.shape], 1.0])
            if self.shape in _HEADS:
                extents, centre = _HEADS[self.shape]
                head = trimesh.creation.box(extents=np.asarray(extents) * s)
                head.apply_translation(np.asarray(centre) * s)
                m = trimesh.util.concatenate([m, head])
            m.apply_translation([0, 0, -m.bounds[:, 2].sum() / 2 if self.shape in _HEADS else -profile[:, 1].max() / 2])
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
        shape, params = _PRIMITIVE_SHAPE.get(name, name), dict(_PRIMITIVES[name])
    elif name in _PROFILES:
        shape, params = name, ({"contact_stiffness": _SOFT[name]} if name in _SOFT else {})
    else:
        raise KeyError(f"unknown object {name!r}; known: {', '.join([*_PRIMITIVES, *_PROFILES])}")
    object_class = _CLASSES.get(name, name)
    spec = ObjectSpec(
        name=name, object_class=object_class, shape=shape, scale=scale, mass=_MASSES[name] * scale**3, params=params
    )
    return replace(spec, **overrides)


def file_object(
    path: str | Path, *, scale: float = 1.0, mass: float = 0.3, friction: float = 0.8, object_class: str = "user"
) -> ObjectSpec:
    """An object from a user's URDF or mesh file (OBJ, STL, PLY: anything trimesh reads)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such object file")
    shape = "urdf" if path.suffix.lower() == ".urdf" else "mesh"
    return ObjectSpec(
        name=path.stem,
        object_class=object_class,
        shape=shape,
        scale=scale,
        mass=mass,
        friction=friction,
        path=str(path),
    )


_MESH_DIR = Path(tempfile.gettempdir()) / "graspbench-meshes"


def _mesh_file(spec: ObjectSpec) -> str:
    text = trimesh.exchange.obj.export_obj(spec.mesh())
    key = hashlib.sha1(text.encode()).hexdigest()[:16]  # by content: an edited profile never meets a stale file
    path = _MESH_DIR / f"{spec.name}-{key}.obj"
    if not path.exists():
        _MESH_DIR.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{np.random.default_rng().integers(1 << 30)}.tmp")
        tmp.write_text(text)
        tmp.replace(path)  # atomic: parallel workers may race here
    return str(path)


def create_body(p, client: int, spec: ObjectSpec, position, orientation) -> int:
    """Create ``spec`` in PyBullet with its centre of mass at ``position`` (plus ``com_offset``)."""
    if spec.shape == "urdf":
        body = p.loadURDF(spec.path, position, orientation, globalScaling=spec.scale, physicsClientId=client)
    else:
        s = spec.scale
        if spec.shape == "box":
            col = p.createCollisionShape(
                p.GEOM_BOX, halfExtents=list(np.asarray(spec.params["extents"]) * s / 2), physicsClientId=client
            )
        elif spec.shape == "cylinder":
            col = p.createCollisionShape(
                p.GEOM_CYLINDER,
                radius=spec.params["radius"] * s,
                height=spec.params["height"] * s,
                physicsClientId=client,
            )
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
    p.changeDynamics(
        body,
        -1,
        lateralFriction=spec.friction,
        rollingFriction=0.0,
        spinningFriction=spec.params.get("spinning_friction", 0.001),
        physicsClientId=client,
    )
    if "contact_stiffness" in spec.params:  # a soft contact: the body gives under the fingers
        k = spec.params["contact_stiffness"]
        p.changeDynamics(
            body, -1, contactStiffness=k, contactDamping=2 * np.sqrt(k * spec.mass), physicsClientId=client
        )
    if spec.shape != "urdf":
        p.changeDynamics(body, -1, mass=spec.mass, physicsClientId=client)
    return body
