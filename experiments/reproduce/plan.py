"""The experiments of chapters 3-5 as harness runs: which predictor, on which task, how many repeats.

Every run is exactly ``graspbench evaluate PREDICTOR --task TASK --repeats R [--set ...]
[--pose-noise ...]`` (:meth:`Run.command`); the report lists the commands next to its numbers.
The scales differ in repeats only, never in data or protocol: the splits are the tasks' stored
ones, so a smaller scale's units are the first R repeats of a larger one's.

The data is the balanced one, where touch decides (the v2 tasks): chapter 3 on ``sim-hierarchy-v3``
(every node balanced per object x scale x strategy), chapter 4 on ``sim-pose-v1`` (its own four
objects, exploration around one initial grasp), chapter 5 on ``sim-tasks-v1`` (its three task labels;
no v2 of those tasks exists) and on ``sim-partial-observation-v2`` (the stability label on the balanced
hierarchy); tables 3.2 and 3.3 also on ``sim-real-set-v1`` (figure 3.7's nine objects), through the
reproduction's own tasks (:data:`TASK_FILE`, not leaderboard tasks). Beside every model run, the
floors of its task: ``floor-majority`` (chance, measured) and ``floor-joints`` (the strongest model
without touch).

- ``small``: a few repeats of everything (within 45 minutes on two cores once the datasets are here, measured
  before the analytic-label hierarchy's 56 runs were added).
- ``medium``: the thesis' 100 repeats for chapter 4's KLR and its 50 hold-outs for chapter 5's three
  tasks; fewer where a fit is slow (one-shot 20, floors 5, HMMs 2 on the nodes and 6 on the learning
  curve, the BN on the 1,560-grasp stability task 5); within 100 minutes on two cores.
- ``full``: every stored repeat, on the Dask backend.

Examples
--------
>>> runs = thesis_runs("small")
>>> next(r for r in runs if r.key == "sim-pose-touch-box-klr-pose").command()  # doctest: +NORMALIZE_WHITESPACE
'graspbench evaluate klr --task graspbench/sim-pose-touch-box-v2 --repeats 20 --set variant=pose
 --pose-noise 5,10,20,30'
"""

from __future__ import annotations

import json
import shlex
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from graspbench.errors import TaskError
from graspbench.harness.tasks import TASKS, TASKS_ENV, Task, read_task_file

TASK_FILE = Path(__file__).with_name("tasks.toml")  # the reproduction's own tasks, not the leaderboard's

SCALES = ("small", "medium", "full")
POSE_NOISE = (5.0, 10.0, 20.0, 30.0)  # mm (= degrees) of figure 4.14's axis, up to 30 mm / 30 deg
OBJECTS = ("box", "oval_bottle", "cylindrical_bottle", "spray_bottle")  # figure 4.1's four objects
CHAPTER5_TASKS = ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing", "sim-partial-observation")
HMM_TOPOLOGIES = {"left-right": "hmm-lr", "ergodic": "hmm-erg"}
HMM_NODES = (
    "sim-hierarchy-L3-box-box",
    "sim-hierarchy-L3-cylinder-side",
    "sim-hierarchy-L3-sphere-sphere",
    "sim-hierarchy-L3-bottle-side",
    "sim-hierarchy-L3-cylinder-top",
    "sim-hierarchy-L3-bottle-top",
    "sim-hierarchy-L3-sauce_bottle-side",
    "sim-hierarchy-L3-sauce_bottle-top",
)  # table 3.9 on every level-3 node of the hierarchy (an HMM fit is ~15 s per fold)
FLOORS = ("floor-majority", "floor-joints")  # beside every model: chance (measured) and the best model without touch
# Repeats per kind of run and scale (None: every stored repeat). Measured per unit (fold) on 2 cores:
# SVM 0.1-1.7 s, AdaBoost 0.3-1.2 s, floor-joints 0.6-1.7 s, KLR 0.06 s on chapter 4's 40 grasps,
# an HMM 15 s on a 120-grasp node and 23 s on a learning-curve point, the BN 4-14 s per hold-out.
REPEATS = {
    "small": {"oneshot": 5, "floor": 3, "klr": 20, "hmm": 1, "bn": 10, "bn-stability": 2, "curve": 10, "curve-hmm": 2},
    "medium": {
        "oneshot": 20,
        "floor": 5,
        "klr": 100,
        "hmm": 2,
        "bn": 50,
        "bn-stability": 5,
        "curve": 20,
        "curve-hmm": 6,
    },
    "full": {},
}
# Figure 5.6 / table 5.1's variable selection (HITON-style, baselines.bayesnet.select_variables), run on the
# training part of each chapter-5 task's first hold-outs: every variable of table 5.1 graspbench computes
# (cvex is not: the datasets carry no object shape) is a candidate. One selection is a BN fit on the 11 and
# SVM scores of subsets: 0.5-7 s on 2 cores.
SELECTION_TASKS = CHAPTER5_TASKS[:3]
SELECTION_CANDIDATES = ("obcl", "size", "dir", "npos", "rad", "fcon", "iG", "iC", "pG", "pC", "aNV")
SELECTION_HOLDOUTS = {"small": 5, "medium": 20, "full": 50}  # of the 50 hold-outs each task stores
REAL_SET_TASKS = ("sim-real-set-known", "sim-real-set-unknown")  # table 3.2: one classifier, and each object left out
PRIMITIVES = {"cylinder": "sim-real-set-from-cylinder", "box": "sim-real-set-from-box"}  # table 3.3's two models
# Planner trials simulated without selection for table 3.11 (analytic vs physical outcome).
PLANNER_TRIALS = {"small": 120, "medium": 300, "full": 1000}
SIZES_PER_CLASS = (25, 100)  # the learning curve's points nearest the thesis' 50 and 200 samples (tables 3.1, 3.6)
MATCHED_L1_SIZE = 50  # per class: what a level-2 or level-3 node's training folds hold (96 of its 120 grasps)


@dataclass(frozen=True)
class Run:
    """One harness run: ``predictor`` (a registry name, with ``params``) on ``task``."""

    key: str  # the record's file stem under <out>/records
    task: str  # task id
    predictor: str
    params: dict = field(default_factory=dict)
    repeats: int | None = None  # None: every repeat the task stores
    pose_noise: tuple[float, ...] = ()

    def command(self) -> str:
        parts = ["graspbench", "evaluate", self.predictor, "--task", self.task]
        if self.task not in TASKS:  # one of the reproduction's own tasks: the CLI reads them from its file
            parts.insert(0, f"{TASKS_ENV}={TASK_FILE.relative_to(TASK_FILE.parents[2])}")
        if self.repeats is not None:
            parts += ["--repeats", str(self.repeats)]
        for name, value in self.params.items():
            parts += ["--set", f"{name}={value if isinstance(value, str) else json.dumps(value)}"]
        if self.pose_noise:
            parts += ["--pose-noise", ",".join(f"{x:g}" for x in self.pose_noise)]
        return " ".join(shlex.quote(p) for p in parts)


@cache
def own_tasks() -> dict[str, Task]:
    """The reproduction's own tasks (:data:`TASK_FILE`) by id."""
    return {t.id: t for t in read_task_file(TASK_FILE)[1]}


def task_of(task_id: str) -> Task:
    """A run's task: a shipped one, or one of the reproduction's own."""
    return own_tasks()[task_id] if task_id in own_tasks() else TASKS[task_id]


def tid(name: str) -> str:
    """The task id of a short name: the v2 task where one exists (the balanced data), else v1."""
    return f"graspbench/{name}-v2" if f"graspbench/{name}-v2" in {*TASKS, *own_tasks()} else f"graspbench/{name}-v1"


def short(task_id: str) -> str:
    return task_id.removeprefix("graspbench/").rsplit("-v", 1)[0]


HIERARCHY_LABELS = {"lift": "sim-hierarchy", "analytic": "sim-analytic"}  # the label a node predicts: its tasks' prefix


def hierarchy_tasks(label: str = "lift") -> dict[str, list[str]]:
    """The task ids of each level of table 3.4's information hierarchy (on the balanced data), predicting
    the lift (the leaderboard's v2 tasks) or the analytic label (the reproduction's own, :data:`TASK_FILE`)."""
    prefix = HIERARCHY_LABELS[label]
    pool, version = (TASKS, "-v2") if label == "lift" else (own_tasks(), "-v1")
    levels: dict[str, list[str]] = {"L1": [tid(f"{prefix}-L1")], "L2": [], "L3": []}
    for t in pool:
        for level in ("L2", "L3"):
            if t.startswith(f"graspbench/{prefix}-{level}-") and t.endswith(version):
                levels[level].append(t)
    return levels


def _repeats(scale: str, kind: str, task_id: str) -> int | None:
    total = task_of(task_id).protocol.repeats_total
    if total is None:  # logo, transfer: one pass over fixed groups, no repeats to choose
        return None
    cap = REPEATS[scale].get(kind)
    return int(total) if cap is None else min(cap, int(total))


def thesis_runs(scale: str) -> list[Run]:
    """Every harness run the report needs, in the order they are run (cheapest first)."""
    if scale not in SCALES:
        raise TaskError(f"--scale {scale!r}: expected one of {', '.join(SCALES)}")
    runs: list[Run] = []

    def add(name: str, predictor: str, kind: str, suffix: str | None = None, **kw) -> None:
        task_id = tid(name)
        key = f"{name}-{suffix or predictor}"
        runs.append(Run(key, task_id, predictor, repeats=_repeats(scale, kind, task_id), **kw))

    def floors(name: str, model: str) -> None:  # the majority floor costs nothing: it runs the model's repeats
        add(name, "floor-majority", model)
        add(name, "floor-joints", "floor")

    nodes = [short(t) for t in sum(hierarchy_tasks().values(), [])]
    objects3 = ("sim-known-object", "sim-unknown-object", "sim-natural-object", "sim-primitive-to-natural")
    for name in [*nodes, *objects3]:  # tables 3.4 (levels), 3.2 (known/unknown), 3.5 (primitive -> natural)
        for p in ("svm", "adaboost"):
            add(name, p, "oneshot")
        floors(name, "oneshot")
    for name in [*(n for n in nodes if "-L2-" in n), "sim-known-object", "sim-unknown-object"]:
        for p in ("svm", "adaboost"):  # tables 3.2 and 3.7: the same models without the joints
            add(name, p, "oneshot", f"{p}-nojoints", params={"joints": False})
    for p in ("svm", "adaboost"):  # tables 3.1 and 3.6, and level 1 at a level-2 node's training size
        add("sim-sample-size", p, "curve")
    add("sim-sample-size", "hmm", "curve-hmm", params={"topology": "left-right"})
    floors("sim-sample-size", "curve")
    for o in OBJECTS:  # figures 4.11-4.14: KLR on touch, pose and both, per object, pose noise at test time
        name = f"sim-pose-touch-{o}"
        for variant in ("tactile", "pose", "tactile+pose"):
            noise = POSE_NOISE if variant != "tactile" else ()
            add(name, "klr", "klr", f"klr-{variant}", params={"variant": variant}, pose_noise=noise)
        floors(name, "klr")
    for name in CHAPTER5_TASKS:  # table 5.2: BN full and partial from one network; KLR full and a pose-only KLR
        kind = "bn-stability" if name == "sim-partial-observation" else "bn"
        add(name, "bn", kind)
        add(name, "klr", kind, "klr-full")
        add(name, "klr", kind, "klr-partial", params={"variant": "pose"})
        floors(name, kind)
    for name in [*REAL_SET_TASKS, *PRIMITIVES.values()]:  # tables 3.2 and 3.3 on the real set's nine objects
        for p in ("svm", "adaboost"):
            add(name, p, "oneshot")
            if name in REAL_SET_TASKS:  # table 3.2's columns without the joints
                add(name, p, "oneshot", f"{p}-nojoints", params={"joints": False})
        floors(name, "oneshot")
    for name in (short(t) for t in sum(hierarchy_tasks("analytic").values(), [])):  # table 3.4 on 3.2.1's label
        for p in ("svm", "adaboost"):
            add(name, p, "oneshot")
        floors(name, "oneshot")
    for topology, tag in HMM_TOPOLOGIES.items():  # table 3.9: left-to-right vs ergodic
        for name in HMM_NODES:
            add(name, "hmm", "hmm", tag, params={"topology": topology})
    return runs
