"""The experiments of chapters 3-5 as harness runs: which predictor, on which task, how many repeats.

Every run is exactly ``graspbench evaluate PREDICTOR --task TASK --repeats R [--set ...]
[--pose-noise ...]`` (:meth:`Run.command`); the report lists the commands next to its numbers.
The two scales differ in data and repeats only, never in protocol: the splits are the tasks'
stored ones, so a small-scale run's units are the first R repeats of the full run's.

- ``small``: ``sim-hierarchy-v1`` recorded with 1,500 grasps (the catalogue's 300 leave some level-2
  and level-3 nodes with 2 stable grasps), the catalogue's ``sim-tasks-v1`` (300), a few repeats
  per predictor, the HMMs on two level-3 nodes, 120 unselected planner trials for table 3.11;
  within an hour on two cores.
- ``full``: the recipes recorded at the thesis' sizes (``--thesis-size``), every stored repeat,
  the HMMs over the whole hierarchy (table 3.9), 1,000 planner trials, on the Dask backend.

Examples
--------
>>> runs = thesis_runs("small")
>>> next(r for r in runs if r.key == "sim-pose-touch-box-klr-pose").command()  # doctest: +NORMALIZE_WHITESPACE
'graspbench evaluate klr --task graspbench/sim-pose-touch-box-v1 --repeats 20 --set variant=pose
 --pose-noise 5,10,20,30'
"""

from __future__ import annotations

import json
import shlex
from dataclasses import dataclass, field

from graspbench.errors import TaskError
from graspbench.harness.tasks import TASKS

SCALES = ("small", "full")
POSE_NOISE = (5.0, 10.0, 20.0, 30.0)  # mm (= degrees) of figure 4.14's axis, up to 30 mm / 30 deg
OBJECTS = ("box", "cylinder", "sphere", "bottle", "sauce_bottle")
CHAPTER5_TASKS = ("sim-tasks-hand-over", "sim-tasks-pouring", "sim-tasks-dishwashing")
HMM_TOPOLOGIES = {"left-right": "hmm-lr", "ergodic": "hmm-erg"}
# Repeats of the small scale per predictor (measured on 2 cores: AdaBoost ~1.3 s per unit on
# 113 grasps, the SVM 0.2 s, KLR 0.15 s, an HMM ~20 s, so the HMMs get one repeat of 5 folds).
_SMALL_REPEATS = {"adaboost": 5, "svm": 20, "klr": 20, "hmm": 1, "bn": 10}
# Planner trials simulated without selection for table 3.11 (analytic vs physical outcome).
PLANNER_TRIALS = {"small": 120, "full": 1000}
# Recordings the small scale makes larger than the catalogue's default (episodes).
SMALL_SIZES = {"sim-hierarchy-v1": 1500}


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
        if self.repeats is not None:
            parts += ["--repeats", str(self.repeats)]
        for name, value in self.params.items():
            parts += ["--set", f"{name}={value if isinstance(value, str) else json.dumps(value)}"]
        if self.pose_noise:
            parts += ["--pose-noise", ",".join(f"{x:g}" for x in self.pose_noise)]
        return " ".join(shlex.quote(p) for p in parts)


def _repeats(scale: str, predictor: str, task: str) -> int | None:
    total = TASKS[task].protocol.repeats_total
    if total is None:  # logo, transfer: one pass over fixed groups, no repeats to choose
        return None
    if scale == "full":
        return int(total)
    return min(_SMALL_REPEATS[predictor], int(total))


def _tid(name: str) -> str:
    return f"graspbench/{name}-v1"


def hierarchy_tasks() -> dict[str, list[str]]:
    """The task ids of each level of table 3.4's information hierarchy."""
    levels = {"L1": [_tid("sim-hierarchy-L1")], "L2": [], "L3": []}
    for tid in TASKS:  # the plan runs the version-1 tasks its committed report was made on (docs/thesis)
        for level in ("L2", "L3"):
            if tid.startswith(f"graspbench/sim-hierarchy-{level}-") and tid.endswith("-v1"):
                levels[level].append(tid)
    return levels


def thesis_runs(scale: str) -> list[Run]:
    """Every harness run the report needs, in the order they are run (cheapest first)."""
    if scale not in SCALES:
        raise TaskError(f"--scale {scale!r}: expected one of {', '.join(SCALES)}")
    runs: list[Run] = []

    def add(task_name: str, predictor: str, key: str | None = None, paced_by: str | None = None, **kw) -> None:
        task = _tid(task_name)  # runs compared fold by fold share the repeats of the slower one (paced_by)
        runs.append(
            Run(
                key or f"{task_name}-{predictor}",
                task,
                predictor,
                repeats=_repeats(scale, paced_by or predictor, task),
                **kw,
            )
        )

    one_shot = ("svm", "adaboost")
    for predictor in one_shot:  # tables 3.4 (levels), 3.2 (known/unknown), 3.5 (primitive -> natural)
        for tid in sum(hierarchy_tasks().values(), []):
            add(tid.removeprefix("graspbench/").removesuffix("-v1"), predictor)
        for name in ("sim-known-object", "sim-unknown-object", "sim-natural-object", "sim-primitive-to-natural"):
            add(name, predictor)
    for o in OBJECTS:  # figures 4.11-4.14: KLR on touch, pose and both, per object, pose noise at test time
        for variant in ("tactile", "pose", "tactile+pose"):
            noise = POSE_NOISE if variant != "tactile" else ()
            add(
                f"sim-pose-touch-{o}",
                "klr",
                f"sim-pose-touch-{o}-klr-{variant}",
                params={"variant": variant},
                pose_noise=noise,
            )
    for name in CHAPTER5_TASKS:  # table 5.2: BN full and partial from one network; KLR full and a pose-only KLR
        add(name, "bn")
        add(name, "klr", f"{name}-klr-full", paced_by="bn")
        add(name, "klr", f"{name}-klr-partial", paced_by="bn", params={"variant": "pose"})
    # Table 3.9's left-to-right vs ergodic on two level-3 nodes (an HMM fit takes ~40 s per fold on
    # 100 grasps, so the root and table 3.7's leave-one-object-out wait for the full scale).
    hmm_tasks = ["sim-hierarchy-L3-cylinder-side", "sim-hierarchy-L3-sphere-side"]
    if scale == "full":
        hmm_tasks = [t.removeprefix("graspbench/").removesuffix("-v1") for t in sum(hierarchy_tasks().values(), [])] + [
            "sim-unknown-object",
            "sim-known-object",
        ]
    for topology, short in HMM_TOPOLOGIES.items():
        for name in hmm_tasks:
            add(name, "hmm", f"{name}-{short}", params={"topology": topology})
    return runs
