"""Versioned dataset recipes for the PyBullet rig.

A recipe fixes everything but the seed and the episode count: which (object, scale, strategy)
combinations trials cycle through, the outcome test and the trial settings. Trial ``i`` of a
recording with seed ``s`` uses combination ``i % n`` and the random generator
``default_rng([s, i])``, so any trial can be re-run alone, in any worker, in any order.

``sim-hierarchy`` (v1) is the thesis' simulated set of 3.3.2 at laptop size: the five objects of
figure 3.4 at scales 0.75, 1.0 and 1.25, with the spherical strategy (levels 1-2) on every object
and the shape-specific side and top grasps (level 3) where the thesis used them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from recorders.pybullet_rig.objects import SCALES, THESIS_SIMULATED, ObjectSpec, file_object, thesis_object
from recorders.pybullet_rig.trial import OutcomeTest, TrialSettings

FILE_SUFFIXES = (".urdf", ".obj", ".stl", ".ply", ".off", ".glb")


@dataclass(frozen=True)
class Recipe:
    name: str
    version: int
    combos: tuple[tuple[str, float, str], ...]  # (object name, scale, strategy)
    default_episodes: int
    balanced: bool
    settings: TrialSettings = field(default_factory=TrialSettings)
    description: str = ""

    @property
    def id(self) -> str:
        return f"{self.name}-v{self.version}"

    def trial(self, index: int, seed: int) -> tuple[ObjectSpec, str, np.random.Generator]:
        name, scale, strategy = self.combos[index % len(self.combos)]
        return object_named(name, scale), strategy, np.random.default_rng([seed, index])


def object_named(name: str, scale: float) -> ObjectSpec:
    """A thesis object by name, or a user's URDF or mesh file by path."""
    if name.lower().endswith(FILE_SUFFIXES):
        return file_object(name, scale=scale)
    return thesis_object(name, scale=scale)


_HIERARCHY_STRATEGIES = {
    "box": ("spherical", "side"),
    "cylinder": ("spherical", "side", "top"),
    "sphere": ("spherical", "side"),
    "bottle": ("spherical", "side", "top"),
    "sauce_bottle": ("spherical", "side", "top"),
}

RECIPES = {
    "sim-hierarchy": Recipe(
        name="sim-hierarchy",
        version=1,
        # Objects vary fastest, then scales, then strategies, so that even a short recording covers every object.
        combos=tuple((o, s, st) for st in ("spherical", "side", "top") for s in SCALES for o in THESIS_SIMULATED
                     if st in _HIERARCHY_STRATEGIES[o]),
        default_episodes=300,
        balanced=True,
        settings=TrialSettings(outcome=OutcomeTest(kind="staged")),
        description="Thesis 3.3.2 at laptop size: box, cylinder, sphere, bottle, sauce bottle at three scales; "
                    "spherical grasps on all, side and top grasps where the thesis used them; staged outcome test "
                    "(lift, transport, rotate +-120 deg, push), stable once rotated; balanced stable/unstable.",
    ),
    "sim-tasks": Recipe(
        name="sim-tasks",
        version=1,
        combos=tuple((o, 1.0, st) for st in ("spherical", "side", "top") for o in ("bottle", "sauce_bottle", "shampoo", "cup", "mug")),
        default_episodes=300,
        balanced=False,
        settings=TrialSettings(outcome=OutcomeTest(kind="tasks")),
        description="Thesis 5.2.2 in simulation: bottles (bottle, sauce bottle, shampoo) and cups and mugs; spherical, "
                    "side and top grasps; after the lift a horizontal transport (Tr), a tilt to 90 deg (R90) and on to "
                    "180 deg (R180) give the task labels hand-over (Tr held), pouring (R90 held, top free) and "
                    "dishwashing (R180 held, top free); stable once transported; not balanced (each task is "
                    "stratified by its own label).",
    ),
}


def get_recipe(name: str) -> Recipe:
    try:
        return RECIPES[name]
    except KeyError:
        raise KeyError(f"unknown recipe {name!r}; known: {', '.join(RECIPES)}") from None
