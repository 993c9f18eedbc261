"""``graspbench compare RECORD...``: predictors on one task, with corrected resampled t-tests."""

from __future__ import annotations

NAME = "compare"
HELP = "compare result records of one task (significance by the corrected resampled t-test)"


def add_arguments(parser) -> None:
    parser.add_argument("records", nargs="+", help="result record files (.json)")
    parser.add_argument("--metric", help="metric to compare (default: the task's main score)")


def run(args) -> int:
    from graspbench.errors import TaskError
    from graspbench.harness.metrics import METRICS
    from graspbench.harness.results import compare_table, load, rescore

    if args.metric and args.metric not in METRICS:
        raise TaskError(f"--metric {args.metric!r}: known metrics are {', '.join(METRICS)}")
    print(compare_table([rescore(load(p)) for p in args.records], args.metric))
    return 0
