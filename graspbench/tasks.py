"""Benchmark tasks as data: dataset, episode selection, modalities, protocol, main score, version.

A task id reads ``graspbench/<name>-v<version>``. The task owns its splits: the first time it meets
a dataset it draws them from its seed (:mod:`graspbench.splits`) and stores them in the split
store (``$GRASPBENCH_SPLITS``, default ``~/.cache/graspbench/splits``) under the task id and the
dataset's fingerprint; every later run, with any predictor, is served that file. A stored file
whose protocol or seed no longer matches the task is an error, not silently redrawn.

:data:`TASKS` ships the thesis' tracks on the PyBullet rig's ``sim-hierarchy-v1`` recipe: the
information hierarchy (levels 1-3, chapter 3.3.2), unknown objects (leave one object out),
primitive -> natural transfer, sample-size curves, and pose + touch per object (chapter 4).
A task file (the JSON of :meth:`Task.to_dict`) given by path works the same way.

Examples
--------
>>> get_task("graspbench/sim-hierarchy-L3-cylinder-side-v1").selection
{'object_id': ['cylinder@0.75', 'cylinder@1.00', 'cylinder@1.25'], 'strategy': 'side'}
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from graspbench.dataset import GraspDataset, load
from graspbench.errors import DatasetError, TaskError
from graspbench.fingerprint import fingerprint
from graspbench.modalities import PREDICTOR_MODALITIES
from graspbench.sensors import PRESETS
from graspbench.sensorshift import RANDOMISED
from graspbench.splits import Splits, draw_splits

SPLIT_STORE_ENV = "GRASPBENCH_SPLITS"
DATA_ENV = "GRASPBENCH_DATA"


@dataclass(frozen=True)
class Task:
    name: str
    version: int
    dataset: str  # the dataset's name, e.g. the recipe id "sim-hierarchy-v1"
    selection: dict = field(default_factory=dict)  # episode-field criteria, as GraspDataset.filter takes them
    modalities: tuple[str, ...] = PREDICTOR_MODALITIES
    protocol: dict = field(default_factory=lambda: {"kind": "rdcv", "repeats": 100, "outer": 5, "inner": 5})
    main_score: str = "accuracy"
    seed: int = 0
    description: str = ""
    thesis: str = ""  # where in the thesis this track comes from
    revision: str | None = None  # dataset fingerprint the task is pinned to (None: any, splits stored per fingerprint)
    deprecated: str | None = None  # why a newer version replaces this one
    target: str = "label"  # what is predicted: the stability label, or a task label of schema.TASK_NAMES

    @property
    def id(self) -> str:
        return f"graspbench/{self.name}-v{self.version}"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["modalities"] = list(self.modalities)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Task:
        d = dict(d)
        d["modalities"] = tuple(d.get("modalities", cls.modalities))
        return cls(**d)

    # --- the episodes and splits a run is served -------------------------------------------------
    def select(self, dataset: GraspDataset) -> GraspDataset:
        """The task's episodes (all modalities; the harness restricts what the predictor sees)."""
        if self.deprecated:
            warnings.warn(f"{self.id} is deprecated: {self.deprecated}", DeprecationWarning, stacklevel=2)
        if self.revision and fingerprint(dataset.root) != self.revision:  # cached: hashed once
            raise DatasetError(f"{dataset.root}: fingerprint {fingerprint(dataset.root)} is not the revision "
                               f"{self.revision} task {self.id} is pinned to")
        view = dataset
        if self.protocol.get("kind") == "transfer":
            view = _union(dataset, self.protocol["train"], self.protocol["test"])
        picked = view.filter(**self.selection) if self.selection else view
        if self.target != "label":  # episodes without this task's label (-1) are not part of the task
            picked = picked[np.flatnonzero(self._task_column(picked) >= 0)]
        if not len(picked):
            raise DatasetError(f"{dataset.root}: no episode matches task {self.id}'s selection {self.selection}"
                               + ("" if self.target == "label" else f" with a {self.target} label"))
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
        if self.protocol.get("group_by"):
            groups[self.protocol["group_by"]] = episodes.episode_field(self.protocol["group_by"])
        masks = None
        if self.protocol.get("kind") == "transfer":
            masks = {side: _matches(episodes, self.protocol[side]) for side in ("train", "test")}
        s = draw_splits(self.protocol, self.targets(episodes), groups=groups, seed=self.seed, masks=masks,
                        episode_index=episodes.episode_index)
        s.meta.update(task=self.id)
        return s

    def splits(self, episodes: GraspDataset, *, store: str | Path | None = None) -> Splits:
        """The stored splits of this task on ``episodes``' dataset, drawn and stored on first use."""
        path = split_path(self, episodes.root, store)
        if path.exists():
            s = Splits.load(path)
            if _drawn(s.meta.get("protocol", {})) != _drawn(self.protocol) or s.meta.get("seed") != self.seed:
                raise DatasetError(f"{path}: stored splits were drawn for another protocol or seed than {self.id}'s")
            if not np.array_equal(s.episode_index, episodes.episode_index):
                raise DatasetError(f"{path}: stored splits list other episodes than {self.id} selects now")
            return s
        s = self.draw(episodes)
        s.save(path)
        return s


def task_label(episodes: GraspDataset, name: str) -> np.ndarray:
    """One task label of every episode (``schema.TASK_NAMES``): 1 good, 0 bad, -1 not recorded."""
    from graspbench.schema import TASK_NAMES

    if name not in TASK_NAMES:
        raise TaskError(f"target {name!r}: expected 'label' or one of {', '.join(TASK_NAMES)}")
    return np.asarray(episodes.episode_field("task_labels"))[:, TASK_NAMES.index(name)].astype(int)


def _drawn(protocol: dict) -> dict:
    """The protocol fields the splits depend on (``repeats_for`` only picks a prefix of them;
    ``partial_modalities`` and the sensors only change what a predictor is shown)."""
    return {k: v for k, v in protocol.items()
            if k not in ("repeats_for", "partial_modalities", "train_sensor", "test_sensors")}


def _matches(episodes: GraspDataset, criteria: dict) -> np.ndarray:
    keep = set(episodes.filter(**criteria).episode_index.tolist())
    return np.isin(episodes.episode_index, list(keep))


def _union(dataset: GraspDataset, a: dict, b: dict) -> GraspDataset:
    return dataset[np.flatnonzero(_matches(dataset, a) | _matches(dataset, b))]


def split_path(task: Task, dataset_root: str | Path, store: str | Path | None = None) -> Path:
    store = Path(store or os.environ.get(SPLIT_STORE_ENV) or Path.home() / ".cache" / "graspbench" / "splits")
    return store / f"{task.name}-v{task.version}" / f"{fingerprint(dataset_root)}.npz"


def resolve_data(task: Task, data: str | Path | None) -> GraspDataset:
    """The dataset a run uses: ``data`` if given, else ``$GRASPBENCH_DATA/<task.dataset>``, else the
    downloaded or regenerated copy of ``task.dataset`` in the cache (``graspbench download``)."""
    if data is None:
        from graspbench.download import cached_copy

        base = os.environ.get(DATA_ENV)
        data = Path(base) / task.dataset if base else cached_copy(task.dataset)
        if data is None:
            raise DatasetError(f"task {task.id} needs dataset {task.dataset!r}: `graspbench download {task.dataset}` "
                               f"(--regenerate to record it), pass --data PATH, or set {DATA_ENV} to a folder "
                               f"holding {task.dataset}/")
    return load(data)


# --- the shipped tracks ----------------------------------------------------------------------------
# Repeats the default benchmark gives the baselines whose fits are slow (measured on 2 cores: AdaBoost
# 0.5-1 s per fit, the SVM's 25-point grid, the two-HMM 1-4 s per grid point and fold, the GRU 1-8 s): the splits are the
# same R = 100, these predictors are scored on the first R of them.
_FEWER = {"adaboost": 10, "svm": 50, "klr": 100, "hmm": 1, "gru": 1}
_RDCV = {"kind": "rdcv", "repeats": 100, "outer": 5, "inner": 5, "repeats_for": _FEWER}
_OBJECTS = ("box", "cylinder", "sphere", "bottle", "sauce_bottle")
_SCALES = (0.75, 1.0, 1.25)
_LEVEL3 = {"box": ("side",), "cylinder": ("side", "top"), "sphere": ("side",), "bottle": ("side", "top"),
           "sauce_bottle": ("side", "top")}
_ONE_SHOT = ("tactile", "joints", "sequence")  # what the thesis' chapter 3 classifiers see


def _instances(name: str) -> list[str]:
    """The recipe's object ids of one object at every scale (``object_class`` lumps both bottles)."""
    return [f"{name}@{scale:.2f}" for scale in _SCALES]


def _catalogue() -> list[Task]:
    ds = "sim-hierarchy-v1"
    tasks = [Task("sim-hierarchy-L1", 1, ds, {"strategy": "spherical"}, _ONE_SHOT, _RDCV,
                  description="Level 1: spherical grasps on every object and scale; touch and joints only.",
                  thesis="3.3.1-3.3.2, table 3.4 (root)")]
    for o in _OBJECTS:
        tasks.append(Task(f"sim-hierarchy-L2-{o}", 1, ds, {"object_id": _instances(o), "strategy": "spherical"}, _ONE_SHOT,
                          _RDCV, description=f"Level 2: spherical grasps on the {o} (shape known).",
                          thesis="3.3.2, table 3.4 (level 2)"))
        for st in _LEVEL3[o]:
            tasks.append(Task(f"sim-hierarchy-L3-{o}-{st}", 1, ds, {"object_id": _instances(o), "strategy": st}, _ONE_SHOT,
                              _RDCV, description=f"Level 3: {st} grasps on the {o} (shape and grasp known).",
                              thesis="3.3.2, table 3.4 (level 3)"))
    for o in _OBJECTS:
        tasks.append(Task(f"sim-pose-touch-{o}", 1, ds, {"object_id": _instances(o)}, ("tactile", "pose", "joints", "sequence"), _RDCV,
                          description=f"Touch and object-relative hand pose on the {o}, every strategy (chapter 4).",
                          thesis="4.3.2-4.3.3, figures 4.11-4.12"))
    tasks += [
        Task("sim-unknown-object", 1, ds, {}, _ONE_SHOT, {"kind": "logo", "group_by": "object_class", "inner": 5},
             description="Known vs unknown objects: leave one object class out; inner folds grouped by object too.",
             thesis="3.3.2 (known/unknown objects)"),
        Task("sim-known-object", 1, ds, {}, _ONE_SHOT, _RDCV,
             description="Known objects: one classifier over every object, the test objects' other grasps in training.",
             thesis="3.3.2 (one classifier on all objects: 78.6 %), tables 3.2 and 3.7 (known)"),
        Task("sim-natural-object", 1, ds, {"object_class": ["bottle", "sauce_bottle"]}, _ONE_SHOT, _RDCV,
             description="The bottles' grasps classified by a model trained on the bottles (table 3.5's italic row).",
             thesis="3.3.2, tables 3.5 and 3.10 (the natural object's own model)"),
        Task("sim-primitive-to-natural", 1, ds, {}, _ONE_SHOT,
             {"kind": "transfer", "train": {"object_class": ["box", "cylinder", "sphere"]},
              "test": {"object_class": ["bottle", "sauce_bottle"]}, "inner": 5},
             description="Train on the primitive shapes, test on the bottles.", thesis="3.3.2, table 3.5"),
        Task("sim-sample-size", 1, ds, {}, _ONE_SHOT,
             {"kind": "learning_curve", "sizes_per_class": [50, 100, 150, 200], "repeats": 20, "test_size": 0.2,
              "inner": 5, "repeats_for": {"adaboost": 5, "svm": 10, "hmm": 1, "gru": 1}},
             description="Learning curve: 50-200 training grasps per class, fixed 20% hold-outs.",
             thesis="3.3.2 (sample-size curves)"),
        # Chapter 5's protocol (50 hold-outs of 20%, AUC) on the stability label: a predictor with
        # predict_proba_partial (the BN) is also scored knowing only the object and the hand pose.
        Task("sim-partial-observation", 1, ds, {}, ("object", "pose", "joints", "tactile"),
             {"kind": "holdout", "repeats": 50, "test_size": 0.2, "inner": 5, "partial_modalities": ["object", "pose"],
              "repeats_for": {"adaboost": 10, "svm": 10, "hmm": 1, "gru": 1}},
             main_score="roc_auc",
             description="Stability from object, hand pose, joints and touch; partial observation: object and pose only.",
             thesis="5.4.2 (full vs partial observation), on the stability label"),
    ]
    for target, what in (("hand_over", "transported stably"), ("pouring", "tilted to 90 deg stably, top free"),
                         ("dishwashing", "turned upside down stably, top free")):
        tasks.append(Task(f"sim-tasks-{target.replace('_', '-')}", 1, "sim-tasks-v1", {}, ("object", "pose", "joints", "tactile"),
                          {"kind": "holdout", "repeats": 50, "test_size": 0.2, "inner": 5,
                           "partial_modalities": ["object", "pose"],
                           "repeats_for": {"adaboost": 10, "svm": 10, "hmm": 1, "gru": 1}},
                          main_score="roc_auc", target=target,
                          description=f"Task-oriented: is the grasp good for {target.replace('_', '-')} ({what})? "
                                      "Partial observation: object and pose only.",
                          thesis="5.2.2, 5.4.2, table 5.2"))
    # The sensor-shift track: train on the grasps felt through one sensor, test the held-out grasps
    # through every sensor. One protocol and seed for all, so every task draws the same splits.
    shift = {"kind": "rdcv", "repeats": 10, "outer": 5, "inner": 5, "test_sensors": list(PRESETS),
             "repeats_for": {"hmm": 1, "gru": 1}}
    for a in (*PRESETS, RANDOMISED):
        trained = ("sensors drawn per episode around the thesis sensor (domain randomisation)" if a == RANDOMISED
                   else f"the {a!r} sensor")
        tasks.append(Task(f"sim-sensor-shift-{a}", 1, ds, {}, _ONE_SHOT, {**shift, "train_sensor": a},
                          description=f"Sensor shift: fit on every grasp's touch through {trained}; the held-out "
                                      "grasps are scored through every preset sensor (variants sensor_<preset>).",
                          thesis="6.1 (classifiers trained on simulated touch failed on the real sensor)"))
    return tasks


TASKS: dict[str, Task] = {t.id: t for t in _catalogue()}


def get_task(name_or_path: str) -> Task:
    """A shipped task by id (``graspbench/`` and ``-vN`` may be left off), or a task JSON file."""
    if name_or_path.endswith(".json"):
        path = Path(name_or_path)
        try:
            return Task.from_dict(json.loads(path.read_text()))
        except (OSError, ValueError, TypeError) as exc:
            raise TaskError(f"{path}: not a task file ({exc})") from None
    key = name_or_path if name_or_path.startswith("graspbench/") else f"graspbench/{name_or_path}"
    if key in TASKS:
        return TASKS[key]
    latest = sorted((t for t in TASKS.values() if f"graspbench/{t.name}" == key), key=lambda t: t.version)
    if latest:
        return latest[-1]
    raise TaskError(f"unknown task {name_or_path!r}; `graspbench tasks` lists them")
