"""Versioned dataset recipes for the PyBullet rig, one TOML file each in ``recipes/``.

A recipe fixes everything but the seed and the episode count: which (object, scale, strategy)
combinations trials cycle through, the options of each strategy, the outcome test, and how the
kept episodes are balanced. Trial ``i`` of a recording with seed ``s`` uses combination
``i % n``, round ``i // n`` of it, and the random generator ``default_rng([s, i])``, so any trial
can be re-run alone, in any worker, in any order.

The shipped files are meant to be read and copied: ``graspbench record --rig pybullet --recipe
my-copy.toml`` records a recipe from a file. A name without a version (``sim-hierarchy``) means
the newest shipped version; ``sim-hierarchy-v1`` pins one. ``--thesis-size`` records the size the
thesis used instead of the laptop default.

Balance: a balanced recipe keeps half stable and half unstable episodes, either over the whole
recording (``balance_by = []``) or within every group of the fields named in ``balance_by``
(``["object"]``: per object; ``["object", "scale", "strategy"]``: per combination), the episodes
shared between groups as evenly as the count allows.

Examples
--------
>>> get_recipe("sim-hierarchy-v1").combos[:2]
(('box', 0.75, 'spherical'), ('cylinder', 0.75, 'spherical'))
>>> get_recipe("sim-planner").balance_by
('object',)
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from graspbench.sensing.tactile_model import TactileModel
from recorders.pybullet_rig.objects import ObjectSpec, file_object, thesis_object
from recorders.pybullet_rig.trial import OutcomeTest, TrialSettings
from recorders.pybullet_rig.variation import Variation

FILE_SUFFIXES = (".urdf", ".obj", ".stl", ".ply", ".off", ".glb")
RECIPE_DIR = Path(__file__).with_name("recipes")
GROUP_FIELDS = ("object", "scale", "strategy")
_KEYS = {
    "name",
    "version",
    "description",
    "episodes",
    "thesis_episodes",
    "balanced",
    "balance_by",
    "objects",
    "scales",
    "strategies",
    "object_strategies",
    "outcome",
    "trial",
    "options",
    "objects_physics",
    "selection",
    "variation",
    "tactile",
}
# What a recipe may set of each object ([objects_physics.<name>]); unset keys keep objects.py's values.
PHYSICS_KEYS = {"mass_kg", "mass_exponent", "friction", "spinning_friction"}


@dataclass(frozen=True)
class Recipe:
    name: str
    version: int
    combos: tuple[tuple[str, float, str], ...]  # (object name, scale, strategy)
    default_episodes: int
    balanced: bool
    settings: TrialSettings = field(default_factory=TrialSettings)
    description: str = ""
    thesis_episodes: int | None = None
    balance_by: tuple[str, ...] = ()  # () balances the whole recording; else per group of these fields
    options: dict = field(default_factory=dict, compare=False)  # strategy -> its keyword options
    source: str = ""  # the file it was read from
    physics: dict = field(default_factory=dict, compare=False)  # object name -> PHYSICS_KEYS overrides
    # "prefix": the kept trials are picked from the recording's longest run of finished indices (v1,
    # v2); "per_group": from each balance group's own run, so a rare class in one group does not hold
    # back the others (recorder.select_per_group).
    selection: str = "prefix"
    variation: Variation | None = None  # per-trial physics (v4's [variation]); None: only the plan varies

    @property
    def id(self) -> str:
        return f"{self.name}-v{self.version}"

    def trial(self, index: int, seed: int) -> tuple[ObjectSpec, str, np.random.Generator]:
        name, scale, strategy = self.combos[index % len(self.combos)]
        return object_named(name, scale, self.physics.get(name)), strategy, np.random.default_rng([seed, index])

    def round(self, index: int) -> int:
        """How many times trial ``index``'s combination came round before it (the planner's hypothesis number)."""
        return index // len(self.combos)

    def group(self, index: int) -> tuple:
        """The balance group of trial ``index`` (``()`` when the recording is balanced as a whole)."""
        combo = dict(zip(GROUP_FIELDS, self.combos[index % len(self.combos)]))
        return tuple(combo[k] for k in self.balance_by)


def object_named(name: str, scale: float, physics: dict | None = None) -> ObjectSpec:
    """A thesis object by name, or a user's URDF or mesh file by path, with a recipe's physics.

    ``physics`` may set ``mass_kg`` (at scale 1), ``mass_exponent`` (mass grows as scale to this
    power: 3 for a solid, 2 for a thin-walled shell), ``friction`` and ``spinning_friction``.
    """
    if name.lower().endswith(FILE_SUFFIXES):
        return file_object(name, scale=scale)
    if not physics:
        return thesis_object(name, scale=scale)  # exactly objects.py's (the v1 and v2 recipes' bytes)
    base = thesis_object(name, scale=1.0)
    mass = physics.get("mass_kg", base.mass) * scale ** physics.get("mass_exponent", 3)
    spec = thesis_object(name, scale=scale, mass=float(mass), friction=float(physics.get("friction", base.friction)))
    if "spinning_friction" in physics:
        spec = replace(spec, params={**spec.params, "spinning_friction": float(physics["spinning_friction"])})
    return spec


def _settings(spec: dict, where: str) -> TrialSettings:
    outcome_fields = {f.name for f in fields(OutcomeTest)}
    outcome = spec.get("outcome", {})
    unknown = set(outcome) - outcome_fields
    if unknown:
        raise ValueError(
            f"{where}: [outcome] has no field {sorted(unknown)[0]!r}; known: {', '.join(sorted(outcome_fields))}"
        )
    trial = dict(spec.get("trial", {}))
    trial_fields = {f.name for f in fields(TrialSettings)} - {"physics", "tactile", "outcome", "thresholds"}
    unknown = set(trial) - trial_fields
    if unknown:
        raise ValueError(
            f"{where}: [trial] has no field {sorted(unknown)[0]!r}; known: {', '.join(sorted(trial_fields))}"
        )
    if "torques" in trial:
        trial["torques"] = tuple(trial["torques"])
    tactile = spec.get("tactile", {})
    tactile_fields = {f.name for f in fields(TactileModel)}
    unknown = set(tactile) - tactile_fields
    if unknown:
        raise ValueError(
            f"{where}: [tactile] has no field {sorted(unknown)[0]!r}; known: {', '.join(sorted(tactile_fields))}"
        )
    try:
        model = TactileModel(**tactile)
    except ValueError as exc:
        raise ValueError(f"{where}: [tactile] {exc}") from None
    return TrialSettings(outcome=OutcomeTest(**outcome), tactile=model, **trial)


def parse_recipe(spec: dict, where: str = "recipe") -> Recipe:
    """A :class:`Recipe` from the contents of a recipe file (see the shipped ones for the fields)."""
    unknown = set(spec) - _KEYS
    if unknown:
        raise ValueError(f"{where}: unknown key {sorted(unknown)[0]!r}; known: {', '.join(sorted(_KEYS))}")
    for key in ("name", "version", "objects", "strategies", "episodes"):
        if key not in spec:
            raise ValueError(f"{where}: missing key {key!r}")
    per_object = spec.get("object_strategies", {})
    stray = set(per_object) - set(spec["objects"])
    if stray:
        raise ValueError(f"{where}: [object_strategies] names {sorted(stray)[0]!r}, which is not in objects")
    from recorders.pybullet_rig.strategies import STRATEGIES

    unknown = [st for st in spec["strategies"] if st not in STRATEGIES]
    if unknown:
        raise ValueError(f"{where}: unknown strategy {unknown[0]!r}; known: {', '.join(STRATEGIES)}")
    for name in spec["objects"]:
        if not name.lower().endswith(FILE_SUFFIXES):
            try:
                thesis_object(name)
            except KeyError as exc:
                raise ValueError(f"{where}: {exc.args[0]}") from None
    balance_by = tuple(spec.get("balance_by", ()))
    if set(balance_by) - set(GROUP_FIELDS):
        raise ValueError(f"{where}: balance_by takes {', '.join(GROUP_FIELDS)}; got {list(balance_by)}")
    # Objects vary fastest, then scales, then strategies, so that even a short recording covers every object.
    combos = tuple(
        (o, float(s), st)
        for st in spec["strategies"]
        for s in spec.get("scales", [1.0])
        for o in spec["objects"]
        if st in per_object.get(o, spec["strategies"])
    )
    if not combos:
        raise ValueError(f"{where}: no (object, scale, strategy) combination")
    selection = spec.get("selection", "prefix")
    if selection not in ("prefix", "per_group"):
        raise ValueError(f"{where}: selection {selection!r}: expected 'prefix' or 'per_group'")
    physics = spec.get("objects_physics", {})
    for name, values in physics.items():
        if name not in spec["objects"]:
            raise ValueError(f"{where}: [objects_physics] names {name!r}, which is not in objects")
        bad = sorted(set(values) - PHYSICS_KEYS)
        if bad:
            raise ValueError(
                f"{where}: [objects_physics.{name}] has no key {bad[0]!r}; known: {', '.join(sorted(PHYSICS_KEYS))}"
            )
    return Recipe(
        name=spec["name"],
        version=int(spec["version"]),
        combos=combos,
        default_episodes=int(spec["episodes"]),
        balanced=bool(spec.get("balanced", True)),
        settings=_settings(spec, where),
        description=" ".join(spec.get("description", "").split()),
        thesis_episodes=spec.get("thesis_episodes"),
        balance_by=balance_by,
        options=spec.get("options", {}),
        source=where,
        physics=physics,
        selection=selection,
        variation=Variation.from_table(spec["variation"], where) if "variation" in spec else None,
    )


def read_recipe(path: str | Path) -> Recipe:
    path = Path(path)
    try:
        spec = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{path}: not a readable recipe file ({exc})") from None
    return parse_recipe(spec, str(path))


def shipped() -> dict[str, Recipe]:
    """Every shipped recipe by id (``sim-hierarchy-v1``)."""
    recipes = (read_recipe(p) for p in sorted(RECIPE_DIR.glob("*.toml")))
    return {r.id: r for r in recipes}


def get_recipe(name: str) -> Recipe:
    """A shipped recipe by id or by name (its newest version), or a recipe file by path."""
    if name.endswith(".toml"):
        if not Path(name).is_file():
            raise KeyError(f"{name}: no such recipe file")
        return read_recipe(name)
    known = shipped()
    if name in known:
        return known[name]
    versions = sorted((r for r in known.values() if r.name == name), key=lambda r: r.version)
    if not versions:
        raise KeyError(f"unknown recipe {name!r}; known: {', '.join(sorted(known))}")
    return versions[-1]
