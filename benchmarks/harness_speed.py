"""Claims: the harness's repeated double cross-validation gives the naive scikit-learn construction's
fold scores exactly and at least 3x faster; the whole default benchmark fits in 60 minutes on two
cores; the distributed backend with 2 workers is at least 1.6x one.

Measured side by side in one run, on a 600-grasp ``sim-hierarchy`` recording of the PyBullet rig
(seed 0, balanced; recorded into ``benchmarks/.cache`` on first use, about 12 minutes):

- harness vs naive: SVM and KLR baselines, R repeats (default 20) of 5 outer x 5 inner folds, each
  with its declared 5 x 5 grid, on the same stored splits and the same number of cores (``--jobs``).
  Naive = per outer fold ``GridSearchCV(predictor, grid, cv=<the unit's inner folds>,
  scoring="accuracy").fit(train).score(test)``, the outer folds spread over the cores with joblib
  (what ``cross_val_score(GridSearchCV(...), n_jobs=2)`` does, with the task's inner splits);
- the default benchmark: every baseline on every shipped task with the task's stated repeats for it
  (``--default`` to run it; it takes most of an hour);
- cluster: the two-HMM baseline's protocol (``--cluster-repeats`` of 5 x 5 folds with its grid) on
  a level-2 task on a Dask cluster on loopback, 1 worker vs 2.

    python benchmarks/harness_speed.py [--repeats 20] [--jobs 2] [--default]

Last line: ``speedup_vs_naive=... scores_identical=... default_benchmark_min=... cluster_speedup=...``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed
from sklearn.model_selection import GridSearchCV

import graspbench
from graspbench.harness.evaluate import evaluate
from graspbench.harness.tasks import TASKS, Task
from graspbench.predictors.registry import make_predictor

CACHE = Path(__file__).parent / ".cache"
DATASET = CACHE / "sim-hierarchy-600"


def dataset() -> graspbench.GraspDataset:
    if not DATASET.exists():
        print(f"recording {DATASET} (600 balanced sim-hierarchy trials, 2 workers) ...", flush=True)
        subprocess.run(
            [
                sys.executable,
                "-m",
                "graspbench.cli.main",
                "record",
                "--rig",
                "pybullet",
                "--recipe",
                "sim-hierarchy-v1",
                "--episodes",
                "600",
                "--workers",
                "2",
                "--seed",
                "0",
                "--out",
                str(DATASET),
            ],
            check=True,
        )
    return graspbench.load(DATASET)


def naive_unit(est, X, y, train, test, folds):
    search = GridSearchCV(est, est.param_grid, cv=folds, scoring="accuracy").fit(X[train], y[train])
    return search.score(X[test], y[test])


def harness_vs_naive(name, ds, task, jobs, store):
    est = make_predictor(name)
    episodes = task.select(ds)
    splits = task.splits(episodes, store=store)
    X, y = episodes, episodes.labels
    start = time.perf_counter()
    record = evaluate(est, task, ds, jobs=jobs, split_store=store)
    t_harness = time.perf_counter() - start
    fresh = graspbench.load(ds.root)  # the naive run starts from a freshly opened dataset too
    X = task.select(fresh)
    start = time.perf_counter()
    naive = Parallel(n_jobs=jobs)(
        delayed(naive_unit)(est, X, y, splits.train(u), splits.test(u), splits.inner_folds(u))
        for u in range(len(splits))
    )
    t_naive = time.perf_counter() - start
    ours = [float(np.mean(np.array(u["pred"]) == np.array(u["y"]))) for u in record["units"]]
    identical = ours == [float(s) for s in naive]
    print(
        f"{name}: harness {t_harness:.1f} s, naive {t_naive:.1f} s, speedup {t_naive / t_harness:.2f}, "
        f"accuracy {np.mean(ours):.4f} (naive {np.mean(naive):.4f}), fold scores identical: {identical}",
        flush=True,
    )
    return t_harness, t_naive, identical


def default_benchmark(ds, jobs, store):
    """Every baseline on every shipped task of sim-hierarchy it can run on, with the task's stated repeats.

    ``ds`` is a sim-hierarchy recording: tasks on other datasets (the sim-tasks-* tasks, which
    predict task labels this recording does not have) are left out.
    """
    total = 0.0
    per_predictor: dict[str, float] = {}
    for name in ("adaboost", "svm", "klr", "hmm", "gru"):
        for task in TASKS.values():
            if not task.dataset.startswith("sim-hierarchy"):
                continue
            est = make_predictor(name)
            if set(graspbench.predictors.contract.predictor_modalities(est)) - set(task.modalities):
                continue
            repeats = None  # each card's budget, as `graspbench evaluate` uses it
            start = time.perf_counter()
            record = evaluate(est, task, ds, jobs=jobs, repeats=repeats, split_store=store)
            took = time.perf_counter() - start
            total += took
            per_predictor[name] = per_predictor.get(name, 0.0) + took
            s = next(iter(record["summary"].values()))["accuracy"]
            print(
                f"  {name:<9}{task.id:<50}{took:8.1f} s  accuracy {s['mean']:.3f} +- {s['std']:.3f} "
                f"({record['splits']['units']} folds, {len(record['failed'])} failed)",
                flush=True,
            )
    for name, took in per_predictor.items():
        print(f"default benchmark, {name}: {took / 60:.1f} min", flush=True)
    return total


def cluster_speedup(ds, store, repeats):
    task = TASKS["graspbench/sim-hierarchy-L2-cylinder-v1"]
    times = {}
    for workers in (1, 2):
        start = time.perf_counter()
        evaluate(make_predictor("hmm"), task, ds, jobs=workers, backend="dask", repeats=repeats, split_store=store)
        times[workers] = time.perf_counter() - start
        print(
            f"hmm on {task.id}, R={repeats}, dask LocalCluster with {workers} worker(s): {times[workers]:.1f} s",
            flush=True,
        )
    return times[1] / times[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--default", action="store_true", help="also run the whole default benchmark")
    parser.add_argument("--cluster-repeats", type=int, default=4)
    parser.add_argument("--skip-naive", action="store_true", help="skip the harness-vs-naive comparison")
    parser.add_argument("--skip-cluster", action="store_true", help="skip the Dask 1-vs-2-worker comparison")
    args = parser.parse_args()
    ds = dataset()
    store = Path(tempfile.mkdtemp(prefix="graspbench-harness-speed-"))
    task = Task(
        "bench-600", 1, "sim-hierarchy-600", protocol={"kind": "rdcv", "repeats": args.repeats, "outer": 5, "inner": 5}
    )
    print(f"{len(ds)} grasps, R={args.repeats}, 5 outer x 5 inner, 5 x 5 grids, {args.jobs} cores", flush=True)
    speedup = identical = cluster = "not-run"
    if not args.skip_naive:
        results = [harness_vs_naive(name, ds, task, args.jobs, store) for name in ("svm", "klr")]
        speedup = f"{sum(r[1] for r in results) / sum(r[0] for r in results):.2f}"
        identical = str(all(r[2] for r in results)).lower()
    if not args.skip_cluster:
        cluster = f"{cluster_speedup(ds, store, args.cluster_repeats):.2f}"
    minutes = f"{default_benchmark(ds, args.jobs, store) / 60:.1f}" if args.default else "not-run"
    print(
        f"speedup_vs_naive={speedup} scores_identical={identical} "
        f"default_benchmark_min={minutes} cluster_speedup={cluster}"
    )


if __name__ == "__main__":
    main()
