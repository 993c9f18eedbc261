"""``graspbench predictors``: the installed predictors and their cards."""

from __future__ import annotations

NAME = "predictors"
HELP = "list installed predictors (entry points in graspbench.predictors)"


def add_arguments(parser) -> None:
    parser.add_argument("--cards", action="store_true", help="load each predictor and print its card")


def run(args) -> int:
    from graspbench.predictors.registry import available_predictors, resolve_predictor

    registry = available_predictors()
    if not registry:
        print("no predictors installed")
    for name, ep in registry.items():
        print(f"{name:24s} {ep.value}")
        if args.cards:
            card = resolve_predictor(name).card
            print(
                f"{'':24s} v{card.version}, modalities {', '.join(card.modalities)}; {card.reference or 'no reference'}"
            )
    return 0
