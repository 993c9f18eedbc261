"""``graspbench evaluate PREDICTOR --task TASK``: score a predictor on a task's stored splits."""

from __future__ import annotations

import json

from graspbench.errors import TaskError

NAME = "evaluate"
HELP = "score a predictor on a benchmark task (repeated double cross-validation etc.) into a result record"


def add_arguments(parser) -> None:
    parser.add_argument("predictor", help="entry-point name or path/to/file.py:Class")
    parser.add_argument("--task", required=True, help="task id (`graspbench tasks`) or a task .json file")
    parser.add_argument("--data", help="the task's dataset (default: $GRASPBENCH_DATA/<dataset>)")
    parser.add_argument("--out", required=True, help="result record to write (.json); <out>.partial.jsonl resumes")
    parser.add_argument("--repeats", type=int, help="use the first R repeats of the stored splits")
    parser.add_argument("--jobs", type=int, default=1, help="parallel folds (default 1)")
    parser.add_argument(
        "--backend",
        default="loky",
        choices=("loky", "threading", "sequential", "dask"),
        help="joblib backend; dask runs on --scheduler or a local cluster on loopback",
    )
    parser.add_argument("--scheduler", help="dask scheduler address, e.g. tcp://10.0.0.2:8786")
    parser.add_argument("--time-limit", type=float, help="seconds per fold before it is recorded as failed")
    parser.add_argument("--memory-limit", type=float, help="MB of resident memory per fold before it fails")
    parser.add_argument("--pose-noise", help="also score under test-time pose noise: comma-separated mm (= deg)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PARAM=JSON",
        help="predictor parameter, e.g. --set variant='\"tactile\"' or --set C=4",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _params(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            raise TaskError(f"--set {pair!r}: expected PARAM=VALUE")
        try:
            out[key] = json.loads(value)
        except ValueError:
            out[key] = value
    return out


def run(args) -> int:
    from graspbench.harness.evaluate import evaluate
    from graspbench.harness.results import main_score
    from graspbench.harness.tasks import get_task
    from graspbench.predictors.registry import make_predictor

    predictor = make_predictor(args.predictor, **_params(args.set))
    task = get_task(args.task)
    noise = [float(x) for x in args.pose_noise.split(",")] if args.pose_noise else None
    record = evaluate(
        predictor,
        task,
        args.data,
        out=args.out,
        repeats=args.repeats,
        jobs=args.jobs,
        backend=args.backend,
        scheduler=args.scheduler,
        time_limit=args.time_limit,
        memory_limit_mb=args.memory_limit,
        pose_noise=noise,
        progress=not args.quiet,
    )
    for tag in record["summary"]:
        s = main_score(record, tag)
        label = f" (train {tag}/class)" if tag else ""
        print(
            f"{task.id} {record['predictor']['name']}{label}: {task.main_score} {s['mean']:.3f} "
            f"+- {s['std']:.3f} [{s['low']:.3f}, {s['high']:.3f}] over {s['n']}"
        )
    for f in record["failed"]:
        print(f"failed: repeat {f['repeat']} fold {f['fold']}: {f['message']}")
    print(f"wrote {args.out} ({record['run']['wall_s']:.1f} s)")
    return 0
