"""``graspbench reproduce thesis [--scale small|medium|full] [--out DIR]``: the thesis' experiments, with verdicts."""

from __future__ import annotations

from pathlib import Path

NAME = "reproduce"
HELP = "re-run the thesis' chapters 3-5 through the harness; a report with each finding's verdict"


def add_arguments(parser) -> None:
    parser.add_argument("name", choices=("thesis",), help="what to reproduce")
    parser.add_argument(
        "--scale",
        choices=("small", "medium", "full"),
        help="small: few repeats (<= 45 min on 2 cores); medium: the thesis' repeats where they fit "
        "(<= 100 min); full: every stored repeat at the thesis' dataset sizes, on Dask (default: the scale "
        "of the reproduction already in --out, else small)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("reproduce-thesis"),
        help="folder for the records, the data it records and the report (rerun to resume)",
    )
    parser.add_argument("--jobs", type=int, default=2, help="parallel folds and simulation workers (default 2)")
    parser.add_argument("--backend", choices=("loky", "dask"), help="default: loky (small, medium), dask (full)")
    parser.add_argument("--scheduler", help="dask scheduler address (default: a local cluster of --jobs workers)")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    parser.add_argument(
        "--check",
        action="store_true",
        help="run nothing: rebuild the page in --out from its committed records and say whether it is the same",
    )


def run(args) -> int:
    from experiments.reproduce import check, reproduce

    if args.check:
        differ = check(args.out)
        if differ:
            print(
                f"{args.out}: {', '.join(differ)} differ from what its records give; rerun the command to rewrite them"
            )
            return 1
        print(f"{args.out}: the page is what its records give, byte for byte")
        return 0
    path = reproduce(  # a --scale other than the one --out holds is refused there, before anything runs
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
