"""The thesis reproduction at scale, measured: a slice of its runs on a Dask cluster on loopback with one
and with two workers (side by side, the same units), and from the per-unit fit times of a finished
reproduction's records the projected CPU time of every scale and the full scale's wall time on two
cores and on a 64-worker cluster.

    python benchmarks/reproduce_scale.py [--records docs/thesis/records] [--repeats 4]

The slice is the mix the reproduction is made of: an SVM on a level-2 node, KLR with pose noise on a
chapter-4 object, an HMM on a level-3 node, the BN on a chapter-5 task. The projection sums, per run
of each scale, its units times the measured seconds per unit of that run's record (the same task and
predictor at the scale the records were made at), and applies the two-versus-one efficiency per
doubling of workers. Last line: ``key=value`` pairs.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from experiments.reproduce.plan import thesis_runs
from graspbench.harness.evaluate import evaluate
from graspbench.harness.results import load
from graspbench.harness.tasks import TASKS, get_task, resolve_data
from graspbench.predictors.registry import make_predictor

SLICE = (
    ("svm", "graspbench/sim-hierarchy-L2-box-v2", {}, None),
    ("klr", "graspbench/sim-pose-touch-box-v2", {"variant": "tactile+pose"}, [10.0, 30.0]),
    ("hmm", "graspbench/sim-hierarchy-L3-box-box-v2", {"topology": "ergodic"}, None),
    ("bn", "graspbench/sim-tasks-pouring-v1", {}, None),
)


def _units(run) -> int:
    p = TASKS[run.task].protocol
    repeats = run.repeats if run.repeats is not None else p.repeats_total
    per_repeat = {"rdcv": getattr(p, "outer", 5), "holdout": 1}.get(p.kind)
    if p.kind == "learning_curve":
        per_repeat = len(p.sizes_per_class)
    if p.kind in ("logo", "transfer"):
        return 4 if p.kind == "logo" else 1
    return int(repeats) * int(per_repeat)


def _slice(repeats: int, scheduler: str, store: Path) -> float:
    start = time.perf_counter()
    for predictor, task_id, params, noise in SLICE:
        task = get_task(task_id)
        evaluate(make_predictor(predictor, **params), task, resolve_data(task, None), jobs=2, backend="dask",
                 scheduler=scheduler, repeats=repeats if predictor != "hmm" else 1, pose_noise=noise,
                 split_store=store)  # fmt: skip
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=Path, default=Path("docs/thesis/records"))
    parser.add_argument("--repeats", type=int, default=4, help="repeats of each run of the slice")
    args = parser.parse_args()
    from distributed import LocalCluster

    t = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, 2):  # the same slice, the same splits: only the worker count differs
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
                t[n] = _slice(args.repeats, cluster.scheduler_address, Path(tmp) / "splits")
    efficiency = t[1] / (2 * t[2])  # of a doubling: 1.0 would halve the time
    per_unit = {}
    for path in sorted(args.records.glob("*.json.gz")):
        r = load(path)
        walls = [u["wall_s"] for u in r["units"] if u.get("wall_s") is not None]
        per_unit[path.name.removesuffix(".json.gz")] = float(np.mean(walls)) if walls else 0.0
    cpu = {}
    for scale in ("small", "medium", "full"):
        cpu[scale] = sum(_units(run) * per_unit.get(run.key, 0.0) for run in thesis_runs(scale))
    missing = [run.key for run in thesis_runs("full") if run.key not in per_unit]
    full_2 = cpu["full"] / (2 * efficiency)
    full_64 = cpu["full"] / (64 * efficiency ** math.log2(64))
    print(f"slice ({args.repeats} repeats of svm, klr with noise, bn; 1 of an hmm) on Dask on loopback: "
          f"1 worker {t[1]:.0f} s, 2 workers {t[2]:.0f} s, 2-vs-1 efficiency {efficiency:.2f}")  # fmt: skip
    for scale, seconds in cpu.items():
        print(f"{scale}: {seconds / 60:.0f} CPU-min of fits (per-unit times of {args.records})")
    print(f"full on 2 workers: {full_2 / 3600:.1f} h; on 64 workers: {full_64 / 3600:.2f} h (dataset sizes "
          "as at the records' scale; --thesis-size recordings are larger and not included)")  # fmt: skip
    if missing:
        print(f"not projected (no record): {', '.join(missing)}")
    print(
        f"dask1_s={t[1]:.1f} dask2_s={t[2]:.1f} efficiency={efficiency:.3f} "
        + " ".join(f"{s}_cpu_min={v / 60:.1f}" for s, v in cpu.items())
        + f" full_2w_h={full_2 / 3600:.2f} full_64w_h={full_64 / 3600:.3f}"
    )


if __name__ == "__main__":
    main()
