"""What varies physically from one trial to the next besides the grasp plan (recipe v4's ``[variation]``).

Up to v3 only the plan varied: every object had one mass, one friction, one centre of mass, lay
exactly where the plan assumed, and the fingers closed with one torque. Then every modality is a
lossy image of the same hand-object pose and the joint angles know as much as touch. A real rig
varies in what the robot does not see:

- ``grip`` the closing torque as a fraction of the recipe's torques (the SDH's rated ones), drawn
  per trial as a controller's current set point is chosen per task. It is *commanded*, so the
  episode stores it (``TrialPhysics.grip``) and a floor may read it with the joints.
- ``transmission`` the fraction of the commanded torque the finger's drive delivers: one current set
  point gives a joint torque that varies with the gear train's friction (its efficiency under partial
  load, and stiction that depends on how the finger came to rest). The robot does not know it, so
  it is *not* stored in the episode (only in the outcomes' physics table); the pads feel its result.
- ``friction`` a factor on the object's friction coefficient: the surface's condition (dust, a
  film of grease, moisture) changes a rubber-on-plastic coefficient by tens of per cent.
- ``mass`` a factor on the object's mass, and ``com_drop`` how far below its geometric centre the
  centre of mass sits, as a fraction of the object's height: a container's fill level. A partly
  filled bottle's contents settle at its bottom, so mass and centre of mass move together: the
  drop is drawn as ``com_drop * (1 - fill)`` where ``fill`` places the mass factor in its range,
  downwards in the world as the object lies (a lying box's contents settle on its side).
  ``no_fill`` names the objects without contents (the ball): neither varies for them.
- ``place_m``, ``yaw_deg``, ``tilt_deg`` where the object really lies against where the plan
  assumes it (the nominal pose): a normal position offset in the horizontal plane, a uniform yaw
  about the vertical and a normal tilt, as an object set down by hand on a fixture. The tracked
  pose in the frames is the real one seen through the tracker's noise.

Each is drawn from a generator of its own (``default_rng([trial seed, 2, 38])``: three words, so it
cannot be the two-word stream of any trial's plan), so the plan and the sensor noise of a trial
are those of the same trial without variation. The ranges and their
sources are in the recipe files.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from recorders.pybullet_rig import quat
from recorders.pybullet_rig.objects import ObjectSpec


@dataclass(frozen=True)
class Variation:
    """The ranges a recipe draws each trial's physics from (``[variation]``; unset: no variation)."""

    grip: tuple[float, float] = (1.0, 1.0)  # uniform, fraction of the recipe's torques
    transmission: tuple[float, float] = (1.0, 1.0)  # uniform, delivered / commanded torque
    friction: tuple[float, float] = (1.0, 1.0)  # uniform factor on the object's friction
    mass: tuple[float, float] = (1.0, 1.0)  # uniform factor on the object's mass (the fill level)
    com_drop: float = 0.0  # centre of mass below the centre at the lowest fill, fraction of the height
    place_m: float = 0.0  # standard deviation of the horizontal placement offset per axis
    yaw_deg: float = 0.0  # yaw uniform in [-yaw_deg, yaw_deg]
    tilt_deg: float = 0.0  # standard deviation of the tilt about a random horizontal axis
    no_fill: tuple[str, ...] = ()  # objects (recipe names) whose mass and centre of mass do not vary

    @classmethod
    def from_table(cls, table: dict, where: str) -> Variation:
        known = {f.name for f in fields(cls)}
        bad = sorted(set(table) - known)
        if bad:
            raise ValueError(f"{where}: [variation] has no key {bad[0]!r}; known: {', '.join(sorted(known))}")
        values = {
            k: (tuple(v) if k == "no_fill" else tuple(float(x) for x in v)) if isinstance(v, list) else float(v)
            for k, v in table.items()
        }
        for name in ("grip", "transmission", "friction", "mass"):
            lo, hi = values.get(name, (1.0, 1.0))
            if not 0 < lo <= hi:
                raise ValueError(f"{where}: [variation] {name} = [{lo}, {hi}]: expected 0 < low <= high")
        return cls(**values)

    def sample(self, trial_seed: int, object_name: str = "") -> TrialPhysics:
        rng = np.random.default_rng([int(trial_seed), 2, 38])
        grip = rng.uniform(*self.grip)
        friction = rng.uniform(*self.friction)
        mass = rng.uniform(*self.mass)
        lo, hi = self.mass
        fill = (mass - lo) / (hi - lo) if hi > lo else 1.0
        if object_name in self.no_fill:
            mass, fill = 1.0, 1.0
        offset = rng.normal(0.0, self.place_m, 2)
        yaw = rng.uniform(-self.yaw_deg, self.yaw_deg)
        tilt = rng.normal(0.0, self.tilt_deg)
        tilt_axis = rng.uniform(0.0, 2 * np.pi)
        transmission = rng.uniform(*self.transmission)  # drawn last: the draws above stay v4's
        return TrialPhysics(
            grip=float(grip),
            friction=float(friction),
            mass=float(mass),
            com_drop=float(self.com_drop * (1.0 - fill)),
            offset_m=(float(offset[0]), float(offset[1])),
            yaw_deg=float(yaw),
            tilt_deg=float(tilt),
            tilt_axis_rad=float(tilt_axis),
            transmission=float(transmission),
        )


@dataclass(frozen=True)
class TrialPhysics:
    """One trial's draw: factors, the centre of mass drop, and the placement."""

    grip: float = 1.0
    friction: float = 1.0
    mass: float = 1.0
    com_drop: float = 0.0
    offset_m: tuple[float, float] = (0.0, 0.0)
    yaw_deg: float = 0.0
    tilt_deg: float = 0.0
    tilt_axis_rad: float = 0.0
    transmission: float = 1.0

    def to_dict(self) -> dict:
        return asdict(self)

    def object(self, spec: ObjectSpec, orientation=(0.0, 0.0, 0.0, 1.0)) -> ObjectSpec:
        """The object with this trial's mass, friction and centre of mass (in its own frame), the
        contents settled downwards in the world for the object lying at ``orientation``."""
        com = np.asarray(spec.com_offset, float)
        if self.com_drop and spec.shape != "urdf":  # a URDF carries its own inertia: left as it is
            down = quat.rotate(quat.conj(np.asarray(orientation, float)), np.array([0.0, 0.0, -1.0]))
            height = float(np.ptp(spec.mesh().vertices @ down))  # the object's extent along the vertical
            com = com + self.com_drop * height * down
        return replace(
            spec, mass=spec.mass * self.mass, friction=spec.friction * self.friction, com_offset=tuple(com.tolist())
        )

    def torques(self, torques) -> tuple[float, ...]:
        """The commanded torques: the set point ``grip`` times the recipe's (stored in the episode)."""
        return tuple(float(t) * self.grip for t in torques)

    def delivered(self, commanded) -> tuple[float, ...]:
        """What the joints really apply for ``commanded`` (not stored: the robot does not know it)."""
        return tuple(float(t) * self.transmission for t in commanded)

    def placement(self, nominal_orientation) -> tuple[np.ndarray, np.ndarray]:
        """Where the object's centre really is and how it is turned, from its nominal pose at the origin."""
        yaw = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), np.deg2rad(self.yaw_deg))
        axis = np.array([np.cos(self.tilt_axis_rad), np.sin(self.tilt_axis_rad), 0.0])
        tilt = quat.from_axis_angle(axis, np.deg2rad(self.tilt_deg))
        orientation = quat.mul(tilt, quat.mul(yaw, np.asarray(nominal_orientation, float)))
        return np.array([*self.offset_m, 0.0]), orientation
