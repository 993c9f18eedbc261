"""Benchmark tasks, declared in data files: dataset, revision, selection, modalities, protocol, score.

A task id reads ``graspbench/<name>-v<version>``. The shipped tasks are declared in
``graspbench/harness/tracks/*.toml``, one file per track (the information hierarchy, pose + touch,
known and unknown objects, transfer, sample size, chapter 5, sensor shift): a ``[track]`` table
(its id, title and what it measures), ``[defaults]`` for every task of the file, and one
``[[tasks]]`` entry per task. More files come from ``$GRASPBENCH_TASKS`` (``os.pathsep``-separated
files or folders of ``.toml`` files), which is how a lab adds a task without touching the code. A
task id declared twice, an unknown key or protocol kind is a one-line error naming the file.

The task owns its splits: the first time it meets a dataset it draws them from its seed
(:mod:`graspbench.harness.splits`) and stores them in the split store (``$GRASPBENCH_SPLITS``,
default ``~/.cache/graspbench/splits``) under the task id and the identity of its episodes (which
trials, with which outcomes: :func:`episode_identity`), so a regenerated copy of the same trials
is served the same splits; every later run, with any predictor, is served that file. A stored
file whose protocol or seed no longer matches the task is an error, not silently redrawn.

Examples
--------
>>> get_task("graspbench/sim-hierarchy-L3-cylinder-side-v1").selection
{'object_id': ['cylinder@0.75', 'cylinder@1.00', 'cylinder@1.25'], 'strategy': 'side'}
>>> get_task("sim-unknown-object").protocol
LeaveOneGroupOut(inner=5, group_by='object_class')
>>> tracks()["hierarchy"].title
'Information hierarchy (thesis 3.3.2)'
"""

from __future__ import annotations

import hashlib
import json
import os
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from functools import lru_cache
from pathlib import Path

import numpy as np

from graspbench.data.dataset import GraspDataset
from graspbench.data.fingerprint import fingerprint
from graspbench.data.modalities import PREDICTOR_MODALITIES
from graspbench.data.schema import TASK_NAMES
from graspbench.errors import DatasetError, TaskError
from graspbench.harness.protocols import Protocol, RepeatedDoubleCV, Transfer, protocol_from_dict
from graspbench.harness.splits import Splits, draw_splits
from graspbench.hub.resolve import load

SPLIT_STORE_ENV = "GRASPBENCH_SPLITS"
DATA_ENV = "GRASPBENCH_DATA"
TASKS_ENV = "GRASPBENCH_TASKS"
TRACKS_DIR = Path(__file__).with_name("tracks")


@dataclass(frozen=True)
class SensorShift:
    """A sensor-shift task's sensors: fit on touch felt through ``train`` (a preset of
    :data:`graspbench.sensing.sensors.PRESETS`, or ``"randomised"``); score the same fold's test
    episodes through each of ``test`` (variants ``sensor_<preset>``)."""

    train: str
    test: tuple[str, ...] = ()


@dataclass(frozen=True)
class Task:
    """One benchmark task (see the module docstring); every field is a key of a task file."""

    name: str
    version: int
    dataset: str  # the dataset's catalogue id, e.g. "sim-hierarchy-v1"
    selection: dict = field(default_factory=dict)  # episode-field criteria, as GraspDataset.filter takes them
    modalities: tuple[str, ...] = PREDICTOR_MODALITIES
    protocol: Protocol = field(default_factory=RepeatedDoubleCV)
    main_score: str = "accuracy"
    seed: int = 0
    description: str = ""
    thesis: str = ""  # where in the thesis this track comes from
    revision: str | None = None  # dataset fingerprint the task is pinned to (None: any, splits stored per fingerprint)
    deprecated: str | None = None  # why a newer version replaces this one
    target: str = "label"  # what is predicted: the stability label, a task label of schema.TASK_NAMES, or "analytic"
    track: str = ""  # the leaderboard table it belongs to (a [track] id)
    partial_modalities: tuple[str, ...] = ()  # also score predict_proba_partial shown only these (chapter 5)
    sensor_shift: SensorShift | None = None
    scores: tuple[str, ...] = ()  # metrics reported beside the main score (the leaderboard, compare)

    def __post_init__(self):
        # Task(..., protocol={"kind": ...}) as written in Python reads the same as a task file.
        object.__setattr__(self, "protocol", protocol_from_dict(self.protocol, source=f"task {self.name}"))
        if isinstance(self.sensor_shift, dict):
            object.__setattr__(
                self, "sensor_shift", SensorShift(self.sensor_shift["train"], tuple(self.sensor_shift.get("test", ())))
            )
        object.__setattr__(self, "modalities", tuple(self.modalities))
        object.__setattr__(self, "partial_modalities", tuple(self.partial_modalities))
        object.__setattr__(self, "scores", tuple(self.scores))

    @property
    def id(self) -> str:
        return f"graspbench/{self.name}-v{self.version}"

    def to_dict(self) -> dict:
        """The task as plain data (what result records store and :meth:`from_dict` reads)."""
        d = asdict(self)
        d["modalities"] = list(self.modalities)
        d["partial_modalities"] = list(self.partial_modalities)
        d["scores"] = list(self.scores)
        d["protocol"] = self.protocol.to_dict()
        if self.sensor_shift is not None:
            d["sensor_shift"] = {"train": self.sensor_shift.train, "test": list(self.sensor_shift.test)}
        return d

    @classmethod
    def from_dict(cls, d: dict, *, source: str = "task") -> Task:
        """A task from plain data; unknown keys are an error naming ``source``."""
        d = {k: v for k, v in d.items() if k != "id"}
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise TaskError(f"{source}: unknown task key {unknown[0]!r} (keys: {', '.join(sorted(known))})")
        missing = [k for k in ("name", "version", "dataset") if k not in d]
        if missing:
            raise TaskError(f"{source}: task {d.get('name', '?')!r} has no {missing[0]!r}")
        if d.get("revision") == "":
            d["revision"] = None
        try:
            return cls(**d)
        except TaskError as exc:  # a protocol's complaint, made before it knew the file's name
            raise TaskError(f"{source}: {exc}") from None
        except (TypeError, ValueError, KeyError) as exc:
            raise TaskError(f"{source}: task {d.get('name', '?')!r}: {exc}") from None

    # --- the episodes and splits a run is served -------------------------------------------------
    def select(self, dataset: GraspDataset) -> GraspDataset:
        """The task's episodes (all modalities; the harness restricts what the predictor sees)."""
        if self.deprecated:
            warnings.warn(f"{self.id} is deprecated: {self.deprecated}", DeprecationWarning, stacklevel=2)
        if self.revision and fingerprint(dataset.root) != self.revision:  # cached: hashed once
            raise DatasetError(
                f"{dataset.root}: fingerprint {fingerprint(dataset.root)} is not the revision "
                f"{self.revision} task {self.id} is pinned to"
            )
        view = dataset
        if isinstance(self.protocol, Transfer):
            view = _union(dataset, self.protocol.train, self.protocol.test)
        picked = view.filter(**self.selection) if self.selection else view
        if self.target != "label":  # episodes without this task's label (-1) are not part of the task
            picked = picked[np.flatnonzero(self._task_column(picked) >= 0)]
        if not len(picked):
            raise DatasetError(
                f"{dataset.root}: no episode matches task {self.id}'s selection {self.selection}"
                + ("" if self.target == "label" else f" with a label for {self.target!r}")
            )
        return picked

    def targets(self, episodes: GraspDataset) -> np.ndarray:
        """What the task predicts for ``episodes`` (1 = stable, or good for the task; 0 otherwise)."""
        if self.target == "label":
            return episodes.labels
        return (self._task_column(episodes) == 1).astype(int)

    def _task_column(self, episodes: GraspDataset) -> np.ndarray:
        try:
            return task_label(episodes, self.target)
        except TaskError as exc:
            raise TaskError(f"task {self.id}: {exc}") from None

    def draw(self, episodes: GraspDataset) -> Splits:
        groups = {}
        if self.protocol.group_by:
            groups[self.protocol.group_by] = episodes.episode_field(self.protocol.group_by)
        masks = None
        if isinstance(self.protocol, Transfer):
            masks = {side: _matches(episodes, getattr(self.protocol, side)) for side in ("train", "test")}
        s = draw_splits(
            self.protocol,
            self.targets(episodes),
            groups=groups,
            seed=self.seed,
            masks=masks,
            episode_index=episodes.episode_index,
        )
        s.meta.update(task=self.id)
        return s

    def splits(self, episodes: GraspDataset, *, store: str | Path | None = None) -> Splits:
        """The stored splits of this task on ``episodes``' dataset, drawn and stored on first use."""
        path = split_path(self, episodes, store)
        if path.exists():
            s = Splits.load(path)
            try:
                stored = protocol_from_dict(s.meta.get("protocol", {}), source=str(path), legacy=True)
            except TaskError:
                stored = None
            if stored != self.protocol or s.meta.get("seed") != self.seed:
                raise DatasetError(f"{path}: stored splits were drawn for another protocol or seed than {self.id}'s")
            if not np.array_equal(s.episode_index, episodes.episode_index):
                raise DatasetError(f"{path}: stored splits list other episodes than {self.id} selects now")
            return s
        s = self.draw(episodes)
        s.save(path)
        return s


@dataclass(frozen=True)
class Track:
    """A leaderboard table: its id (what tasks name in ``track``), title and what it measures."""

    id: str
    title: str
    about: str = ""
    order: int = 100  # where the leaderboard shows it (smaller first)
    source: str = ""  # the file that declared it


ANALYTIC = "analytic"  # thesis 3.2.1's label: stable when the grasp's analytic quality clears its thresholds


def task_label(episodes: GraspDataset, name: str) -> np.ndarray:
    """One task label of every episode (``schema.TASK_NAMES``), or the analytic label (``ANALYTIC``, from
    the recorded quality, :func:`graspbench.data.analytic.analytic_labels`): 1 good, 0 bad, -1 not recorded."""
    if name == ANALYTIC:
        from graspbench.data.analytic import analytic_labels

        return analytic_labels(episodes.episode_field("quality"))
    if name not in TASK_NAMES:
        raise TaskError(f"target {name!r}: expected 'label', {ANALYTIC!r} or one of {', '.join(TASK_NAMES)}")
    return np.asarray(episodes.episode_field("task_labels"))[:, TASK_NAMES.index(name)].astype(int)


def _matches(episodes: GraspDataset, criteria: dict) -> np.ndarray:
    keep = set(episodes.filter(**criteria).episode_index.tolist())
    return np.isin(episodes.episode_index, list(keep))


def _union(dataset: GraspDataset, a: dict, b: dict) -> GraspDataset:
    return dataset[np.flatnonzero(_matches(dataset, a) | _matches(dataset, b))]


def episode_identity(episodes: GraspDataset, targets: np.ndarray) -> str:
    """What a task's splits are drawn from, as a short digest: which trials the episodes are (each
    trial's seed, object and strategy) and their targets, in order. A regenerated dataset with the
    same trials and outcomes has the same identity even where its bytes differ (another machine's
    floating point), so it is served the same splits; the fingerprint still tells the copies apart."""
    h = hashlib.sha256()
    for name in ("seed", "object_id", "strategy"):
        h.update(np.ascontiguousarray(episodes.episode_field(name)).astype(str).astype(bytes).tobytes())
    h.update(np.ascontiguousarray(targets, dtype=np.int8).tobytes())
    return h.hexdigest()[:16]


def split_path(task: Task, episodes: GraspDataset, store: str | Path | None = None) -> Path:
    """Where the task's splits of ``episodes`` (its selection) are stored: by the episodes' identity
    (:func:`episode_identity`), not the dataset's bytes."""
    store = Path(store or os.environ.get(SPLIT_STORE_ENV) or Path.home() / ".cache" / "graspbench" / "splits")
    return store / f"{task.name}-v{task.version}" / f"{episode_identity(episodes, task.targets(episodes))}.npz"


def resolve_data(task: Task, data: str | Path | None) -> GraspDataset:
    """The dataset a run uses: ``data`` if given, else ``$GRASPBENCH_DATA/<task.dataset>``, else the
    downloaded or regenerated copy of ``task.dataset`` in the cache (``graspbench download``)."""
    if data is None:
        from graspbench.hub.download import cached_copy

        base = os.environ.get(DATA_ENV)
        data = Path(base) / task.dataset if base else cached_copy(task.dataset)
        if data is None:
            raise DatasetError(
                f"task {task.id} needs dataset {task.dataset!r}: `graspbench download {task.dataset}` "
                f"(--regenerate to record it), pass --data PATH, or set {DATA_ENV} to a folder "
                f"holding {task.dataset}/"
            )
    return load(data)


# --- task files ---------------------------------------------------------------------------------
_FILE_KEYS = {"track", "defaults", "tasks"}


def read_task_file(path: str | Path) -> tuple[Track, list[Task]]:
    """The track and tasks one ``.toml`` task file declares (see the module docstring)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise TaskError(f"{path}: unreadable task file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise TaskError(f"{path}: not valid TOML ({exc})") from None
    unknown = sorted(set(data) - _FILE_KEYS)
    if unknown:
        raise TaskError(f"{path}: unknown table {unknown[0]!r} (a task file has {', '.join(sorted(_FILE_KEYS))})")
    meta = data.get("track", {})
    if "id" not in meta or "title" not in meta:
        raise TaskError(f"{path}: [track] needs an id and a title")
    extra = sorted(set(meta) - {"id", "title", "about", "order"})
    if extra:
        raise TaskError(f"{path}: [track] has an unknown key {extra[0]!r} (it takes id, title, about, order)")
    track = Track(
        str(meta["id"]), str(meta["title"]), str(meta.get("about", "")), int(meta.get("order", 100)), str(path)
    )
    defaults = data.get("defaults", {})
    entries = data.get("tasks", [])
    if not entries:
        raise TaskError(f"{path}: no [[tasks]] entry")
    tasks = []
    for i, entry in enumerate(entries):
        merged = {**defaults, **entry}
        merged.setdefault("track", track.id)
        tasks.append(Task.from_dict(merged, source=f"{path}: [[tasks]] {i + 1}"))
    return track, tasks


def _task_files() -> list[Path]:
    files = sorted(TRACKS_DIR.glob("*.toml"))
    for item in filter(None, os.environ.get(TASKS_ENV, "").split(os.pathsep)):
        p = Path(item)
        if p.is_dir():
            files += sorted(p.glob("*.toml"))
        elif p.is_file():
            files.append(p)
        else:
            raise TaskError(f"{p}: no such task file or folder (set by ${TASKS_ENV})")
    return files


@lru_cache(maxsize=4)
def _catalogue(files: tuple[Path, ...], stamps: tuple) -> tuple[dict[str, Task], dict[str, Track]]:
    tasks: dict[str, Task] = {}
    where: dict[str, Path] = {}
    track_of: dict[str, Track] = {}
    for path in files:
        track, found = read_task_file(path)
        if track.id in track_of and track_of[track.id].title != track.title:
            raise TaskError(f"{path}: track {track.id!r} is declared by {track_of[track.id].source} with another title")
        track_of.setdefault(track.id, track)
        for task in found:
            if task.id in tasks:
                raise TaskError(f"{path}: task {task.id} is already declared by {where[task.id]}")
            tasks[task.id], where[task.id] = task, path
    return tasks, track_of


def _loaded() -> tuple[dict[str, Task], dict[str, Track]]:
    files = tuple(_task_files())
    return _catalogue(files, tuple(p.stat().st_mtime_ns for p in files))


def all_tasks() -> dict[str, Task]:
    """Every task by id: the shipped task files, then those of ``$GRASPBENCH_TASKS``."""
    return dict(_loaded()[0])


def tracks() -> dict[str, Track]:
    """Every track by id, in the order the leaderboard shows them (their ``order``, then id)."""
    return dict(sorted(_loaded()[1].items(), key=lambda kv: (kv[1].order, kv[0])))


class _Tasks(Mapping):
    """``TASKS``: :func:`all_tasks` as a read-only mapping, read when used (again when a file changes)."""

    def __getitem__(self, key):
        return all_tasks()[key]

    def __iter__(self):
        return iter(all_tasks())

    def __len__(self):
        return len(all_tasks())

    def __repr__(self):
        return f"TASKS({len(self)} tasks)"


TASKS: Mapping[str, Task] = _Tasks()


REFERENCES = TRACKS_DIR / "references.json"


def references() -> dict[str, dict]:
    """Per task id, its measured best floor, best baseline and the lift between them (written by
    ``python -m experiments.task_measures``; empty where nothing was measured)."""
    try:
        return json.loads(REFERENCES.read_text())
    except FileNotFoundError:
        return {}
    except ValueError as exc:
        raise TaskError(f"{REFERENCES}: unreadable ({exc})") from None


def reference_line(task_id: str) -> str:
    """``floor X (name), best baseline Y (name), lift Y - X``, or why there is none."""
    ref = references().get(task_id)
    if not ref:
        return "no floor measured yet (python -m experiments.task_measures)"
    line = f"floor {ref['floor']:.3f} ({ref['best_floor']})"
    if ref.get("best_baseline"):
        line += f", best baseline {ref['baseline']:.3f} ({ref['best_baseline']}), lift {ref['lift']:+.3f}"
    if ref.get("touch_beyond_floor"):
        line += f"; touch beyond the floor: {ref['touch_beyond_floor']}"
    return line + f" ({ref['main_score']})"


def get_task(name_or_path: str) -> Task:
    """A task by id, or from a task file.

    Parameters
    ----------
    name_or_path : str
        A task id (``graspbench/`` and ``-vN`` may be left off; a name alone is its newest version),
        a ``.json`` task (as records and leaderboards store them), or a ``.toml`` task file that
        declares exactly one task.

    Returns
    -------
    Task
        The task.
    """
    if name_or_path.endswith(".json"):
        path = Path(name_or_path)
        try:
            return Task.from_dict(json.loads(path.read_text()), source=str(path))
        except (OSError, ValueError) as exc:
            raise TaskError(f"{path}: not a task file ({exc})") from None
    if name_or_path.endswith(".toml"):
        _, found = read_task_file(name_or_path)
        if len(found) != 1:
            raise TaskError(
                f"{name_or_path}: declares {len(found)} tasks; name one by id and add the file to ${TASKS_ENV}"
            )
        return found[0]
    known = all_tasks()
    key = name_or_path if name_or_path.startswith("graspbench/") else f"graspbench/{name_or_path}"
    if key in known:
        return known[key]
    latest = sorted((t for t in known.values() if f"graspbench/{t.name}" == key), key=lambda t: t.version)
    if latest:
        return latest[-1]
    from graspbench.utils.names import did_you_mean

    hint = did_you_mean(name_or_path.removeprefix("graspbench/"), {t.name for t in known.values()})  # newest versions
    raise TaskError(f"unknown task {name_or_path!r}{hint}; `graspbench tasks` lists them")
