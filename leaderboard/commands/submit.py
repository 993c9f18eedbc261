"""``graspbench submit PREDICTOR --task TASK...``: check, run in the sandbox, and file signed records."""

from __future__ import annotations

NAME = "submit"
HELP = "submit a predictor: check it, run each task's protocol in a sandbox, file signed records in the leaderboard"


def add_arguments(parser) -> None:
    parser.add_argument("predictor", help="entry-point name or path/to/file.py:Class")
    parser.add_argument("--task", action="append", required=True, help="task id or task .json file (repeatable)")
    parser.add_argument("--data", help="dataset (default: $GRASPBENCH_DATA/<task dataset> or the downloaded copy)")
    parser.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")
    parser.add_argument("--repeats", type=int, help="score on the first R repeats (default: the task's for it)")
    parser.add_argument("--jobs", type=int, default=1, help="parallel folds inside the sandbox")
    parser.add_argument(
        "--time-limit", type=float, default=4 * 3600, help="wall-clock seconds for the whole submission"
    )
    parser.add_argument("--memory-limit", type=float, default=8000, help="MB of resident memory for its processes")


def run(args) -> int:
    from leaderboard.submit import submit

    for path in submit(
        args.predictor,
        args.task,
        data=args.data,
        leaderboard=args.leaderboard,
        repeats=args.repeats,
        jobs=args.jobs,
        time_limit=args.time_limit,
        memory_limit_mb=args.memory_limit,
    ):
        print(path)
    return 0
