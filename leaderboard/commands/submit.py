"""``graspbench submit PREDICTOR --task TASK...``: check, run in the sandbox, and file signed records."""

from __future__ import annotations

NAME = "submit"
DEFAULT_BOARD = "my-leaderboard"  # never the shipped records' folder, which ./leaderboard is at the repository root
HELP = "submit a predictor: check it, run each task's protocol label-blind in a sandbox, file signed records"


def add_arguments(parser) -> None:
    parser.add_argument("predictor", help="entry-point name or path/to/file.py:Class")
    parser.add_argument("--task", action="append", required=True, help="task id or task file (repeatable)")
    parser.add_argument("--data", help="dataset (default: $GRASPBENCH_DATA/<task dataset> or the downloaded copy)")
    parser.add_argument(
        "--leaderboard",
        default=DEFAULT_BOARD,
        help=f"leaderboard folder (default ./{DEFAULT_BOARD}, a board of your own; the shipped records' folder "
        "takes records on its tasks' reference data only)",
    )
    parser.add_argument("--repeats", type=int, help="score on the first R repeats (default: the predictor's budget)")
    parser.add_argument("--jobs", type=int, default=1, help="units run in parallel, each in a sandbox of its own")
    parser.add_argument(
        "--time-limit", type=float, default=4 * 3600, help="wall-clock seconds for the whole submission (default 4 h)"
    )
    parser.add_argument(
        "--memory-limit",
        type=float,
        default=8000,
        help="MB of resident memory for each sandbox's processes (default 8000)",
    )
    parser.add_argument(
        "--unisolated",
        action="store_true",
        help="a local trial run without bubblewrap: not isolated, and its records say so",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def run(args) -> int:
    from graspbench.harness.results import data_generation, load, main_score
    from graspbench.hub.download import describe_generation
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
        isolate=not args.unisolated,
        progress=not args.quiet,
    ):
        record = load(path)
        s = main_score(record)
        print(
            f"{record['task']['id']}: {record['task']['main_score']} {s['mean']:.3f} "
            f"[{s['low']:.3f}, {s['high']:.3f}] over {record['splits']['repeats']} of "
            f"{record['splits'].get('repeats_stored', record['splits']['repeats'])} repeats on "
            f"{describe_generation(record['dataset']['name'], data_generation(record))} -> {path}"
        )
    return 0
