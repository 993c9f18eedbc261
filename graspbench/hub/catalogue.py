"""The catalogue of named, versioned graspbench datasets.

An entry says where a dataset comes from (a Hugging Face Hub dataset repo at a pinned revision, or an
archive URL with its sha256), its content fingerprint (:func:`graspbench.data.fingerprint.fingerprint`),
size, licence, the recipe that regenerates it with a rig, and what it is. ``graspbench datasets``
lists the entries, ``graspbench download NAME`` fetches one, ``graspbench.load(NAME)`` downloads
on first use.

The shipped entries are the datasets the shipped tasks name and one per shipped recipe of the
PyBullet rig (each at its recipe's default size, seed 0). None is published on the Hub yet
(``source`` is empty): ``graspbench download NAME --regenerate`` records an equivalent copy with
the PyBullet rig. More entries come from JSON files listed in ``$GRASPBENCH_CATALOGUE``
(``os.pathsep``-separated; each a list of :meth:`DatasetEntry.to_dict` objects), which is also how
a lab catalogues its own archives. A name defined twice is an error, not a silent override.

Examples
--------
>>> get_entry("sim-hierarchy").id  # a name alone: its newest version
'sim-hierarchy-v4'
>>> get_entry("sim-hierarchy-v1").recipe["recipe"]
'sim-hierarchy-v1'
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

from graspbench.data.card import THESIS
from graspbench.errors import DatasetError

CATALOGUE_ENV = "GRASPBENCH_CATALOGUE"


@dataclass(frozen=True)
class DatasetEntry:
    """One catalogued dataset. ``source``: ``{"hub": REPO_ID, "revision": R}`` or ``{"url": URL, "sha256": H}``."""

    name: str
    version: int
    description: str
    license: str = "CC-BY-4.0"
    source: dict = field(default_factory=dict)
    fingerprint: str | None = None  # content fingerprint of the published copy
    size_bytes: int | None = None
    episodes: int | None = None
    recipe: dict = field(default_factory=dict)  # {"rig": ..., "recipe": ..., "episodes": ..., "seed": ...}
    citation: str = ""

    @property
    def id(self) -> str:
        return f"{self.name}-v{self.version}"

    @property
    def published(self) -> bool:
        return bool(self.source)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict, origin: str = "catalogue") -> DatasetEntry:
        try:
            entry = cls(**d)
        except TypeError as exc:
            raise DatasetError(f"{origin}: not a dataset entry ({exc})") from None
        if entry.source and not ({"hub"} <= entry.source.keys() or {"url"} <= entry.source.keys()):
            raise DatasetError(
                f"{origin}: entry {entry.id}: source needs 'hub' (and 'revision') or 'url' (and 'sha256')"
            )
        return entry


SHIPPED = (
    DatasetEntry(
        name="sim-hierarchy",
        version=1,
        description="Grasps of the PyBullet rig's three-finger hand with six tactile pads on the thesis' simulated "
        "objects (box, cylinder, sphere, bottle, sauce bottle at scales 0.75, 1.0, 1.25): spherical "
        "grasps on all, side and top grasps where the thesis used them (chapter 3.3.2); labelled "
        "stable or unstable by the staged lift-transport-rotate-push test; balanced. The dataset "
        "of the shipped sim-hierarchy, sim-pose-touch, unknown-object, transfer and sample-size tasks.",
        episodes=300,
        recipe={"rig": "pybullet", "recipe": "sim-hierarchy-v1", "episodes": 300, "seed": 0},
        citation=THESIS,
    ),
    DatasetEntry(
        name="sim-tasks",
        version=1,
        description="Task-oriented grasps of the PyBullet rig's hand (thesis 5.2.2): bottles (bottle, sauce bottle, "
        "shampoo) and cups and mugs; spherical, side and top grasps; after the lift a transport, a tilt "
        "to 90 deg and on to 180 deg label each grasp good or bad for hand-over, pouring and dishwashing "
        "(pouring and dishwashing also need the top free of the hand). The dataset of the shipped "
        "sim-tasks-* tasks.",
        episodes=300,
        recipe={"rig": "pybullet", "recipe": "sim-tasks-v1", "episodes": 300, "seed": 0},
        citation=THESIS,
    ),
    *(
        DatasetEntry(
            name=name,
            version=version,
            description=about,
            episodes=episodes,
            citation=THESIS,
            recipe={"rig": "pybullet", "recipe": f"{name}-v{version}", "episodes": episodes, "seed": 0},
        )
        for name, version, episodes, about in (
            (
                "sim-hierarchy",
                2,
                312,
                "Thesis 3.3.2 with every strategy of 3.2.2 (spherical on all; box, sphere, side and "
                "top grasps per shape) on the five simulated objects at three scales; staged outcome "
                "test; balanced per object and strategy.",
            ),
            (
                "sim-hierarchy",
                3,
                1560,
                "Thesis 3.3.2 on a rig whose grasps hold and fail in every cell: the five simulated objects at "
                "three scales with every strategy of 3.2.2, SDH finger torques, thin-walled masses, slip "
                "measured at the fingers; balanced per object, scale and strategy (20 stable and 20 unstable in "
                "each of the 39 cells). The dataset of the v2 hierarchy tasks.",
            ),
            (
                "sim-hierarchy",
                4,
                11700,
                "v3's objects, strategies and staged test on the v4 physics: per-trial grip set point, "
                "friction, mass, centre of mass and placement; a pressure image from the skin's compression; "
                "frames under load; 150 stable and 150 unstable in each of the 39 cells. Not yet published: "
                "regenerated from its recipe (hours on two cores; issue 38).",
            ),
            (
                "sim-real-set",
                1,
                180,
                "The nine objects of the thesis' real set (figure 3.7) in simulation, side grasps with "
                "the parallel preshape, staged outcome test; balanced per object.",
            ),
            (
                "sim-planner",
                1,
                120,
                "Box-decomposition planner grasps (thesis 3.4.1) on the five objects of figure 3.9 in "
                "four orientations with the three offsets; analytic quality next to the staged "
                "outcome (table 3.11); balanced per object.",
            ),
            (
                "sim-pose",
                1,
                160,
                "Exploration around initial grasps (thesis 4.3.1) on the four objects of figure 4.1, "
                "standing or lying; 5 cm lift, stable without slip or rotation; half stable per object.",
            ),
            (
                "sim-tasks",
                2,
                350,
                "Planner grasps on three bottles and four mugs with 0.4-1.1 cm of hand-pose noise; "
                "transport, 90 and 180 deg rotations; hand-over, pouring and dishwashing labels with "
                "the free-volume, open-top and mugs-only constraints of thesis 5.2.2.",
            ),
        )
    ),
)


def _user_entries() -> list[tuple[DatasetEntry, str]]:
    out = []
    for path in filter(None, os.environ.get(CATALOGUE_ENV, "").split(os.pathsep)):
        try:
            items = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise DatasetError(f"{path}: unreadable catalogue ({exc}); set by ${CATALOGUE_ENV}") from None
        if not isinstance(items, list):
            raise DatasetError(f"{path}: a catalogue is a JSON list of dataset entries")
        out += [(DatasetEntry.from_dict(d, origin=path), path) for d in items]
    return out


def entries() -> dict[str, DatasetEntry]:
    """Every catalogued dataset by id: the shipped ones, then those of ``$GRASPBENCH_CATALOGUE``."""
    found: dict[str, DatasetEntry] = {e.id: e for e in SHIPPED}
    origin = {e.id: "graspbench" for e in SHIPPED}
    for entry, path in _user_entries():
        if entry.id in found:
            raise DatasetError(f"{path}: dataset {entry.id} is already defined by {origin[entry.id]}")
        found[entry.id], origin[entry.id] = entry, path
    return found


def find_entry(name: str) -> DatasetEntry | None:
    """An entry by id (``sim-hierarchy-v1``) or by name (its latest version); None if not catalogued."""
    known = entries()
    if name in known:
        return known[name]
    versions = sorted((e for e in known.values() if e.name == name), key=lambda e: e.version)
    return versions[-1] if versions else None


def close_names(name: str) -> str:
    """A "did you mean" hint for a name the catalogue does not hold (ids and names), or ""."""
    from graspbench.utils.names import did_you_mean

    known = entries()
    return did_you_mean(name, {*known, *(e.name for e in known.values())})


def get_entry(name: str) -> DatasetEntry:
    """:func:`find_entry`, raising :class:`DatasetError` for a name the catalogue does not hold."""
    entry = find_entry(name)
    if entry is None:
        raise DatasetError(f"unknown dataset {name!r}{close_names(name)}; `graspbench datasets` lists the catalogue")
    return entry
