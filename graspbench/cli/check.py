"""``graspbench check PREDICTOR``: run the predictor contract, naming every failed check."""

from __future__ import annotations

NAME = "check"
HELP = "run check_predictor on an installed predictor or path/to/file.py:Class"


def add_arguments(parser) -> None:
    parser.add_argument("predictor", help="entry-point name or path/to/file.py:Class")
    parser.add_argument("--dataset", help="dataset to check on (default: a small synthetic one)")


def run(args) -> int:
    from graspbench.hub.resolve import load
    from graspbench.predictors.checks import check_predictor
    from graspbench.predictors.registry import resolve_predictor

    cls = resolve_predictor(args.predictor)
    dataset = load(args.dataset) if args.dataset else None
    report = check_predictor(cls(), dataset, raise_on_failure=False)
    print(report)
    return 0 if report.ok else 1
