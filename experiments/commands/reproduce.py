"""``graspbench reproduce thesis [--scale small|full] [--out DIR]``: the thesis' experiments, with verdicts."""

from __future__ import annotations

from pathlib import Path

NAME = "reproduce"
HELP = "re-run the thesis' chapters 3-5 through the harness; a report with each finding's verdict"


def add_arguments(parser) -> None:
    parser.add_argument("name", choices=("thesis",), help="what to reproduce")
    parser.add_argument(
        "--scale",
        default="small",
        choices=("small", "full"),
        help="small: default recordings, few repeats (< 1 h on 2 cores); full: the thesis' sizes",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("reproduce-thesis"),
        help="folder for the records, the data it records and the report (rerun to resume)",
    )
    parser.add_argument("--jobs", type=int, default=2, help="parallel folds and simulation workers (default 2)")
    parser.add_argument("--backend", choices=("loky", "dask"), help="default: loky (small), dask (full)")
    parser.add_argument("--scheduler", help="dask scheduler address (default: a local cluster of --jobs workers)")
    parser.add_argument("--quiet", action="store_true", help="no progress")


def run(args) -> int:
    from experiments.reproduce import reproduce

    path = reproduce(
        args.name,
        scale=args.scale,
        out=args.out,
        jobs=args.jobs,
        backend=args.backend,
        scheduler=args.scheduler,
        progress=not args.quiet,
    )
    print(f"wrote {path}")
    return 0
