"""``graspbench plot RECORD... --out DIR``: the thesis' figures from result records."""

from __future__ import annotations

NAME = "plot"
HELP = "draw ROC, P(stable) distributions, reliability, learning-curve and noise figures from records"


def add_arguments(parser) -> None:
    parser.add_argument("records", nargs="+", help="result record files (.json)")
    parser.add_argument("--out", required=True, help="folder for the figures")
    parser.add_argument("--format", default="png", choices=("png", "svg", "pdf"))


def run(args) -> int:
    from graspbench.harness.plots import plot_records
    from graspbench.harness.results import load

    for path in plot_records([load(p) for p in args.records], args.out, fmt=args.format):
        print(path)
    return 0
