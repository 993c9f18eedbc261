"""``graspbench record --rig NAME ...``: record grasp trials into a dataset.

The shared flags are those of :class:`~graspbench.rigs.RecordRequest`; every installed rig adds
its own, built from its config's fields (``graspbench record --help`` lists them per rig). A flag
of another rig is a one-line error naming the rig it belongs to.
"""

from __future__ import annotations

from pathlib import Path

NAME = "record"
HELP = "record grasp trials with a rig (e.g. --rig pybullet --recipe sim-hierarchy) into a dataset"
_OWNERS: dict[str, set[str]] = {}


def _csv(text: str) -> tuple[str, ...]:
    return tuple(v for v in text.split(",") if v)


def add_arguments(parser) -> None:
    from graspbench.rigs import rig_configs
    from graspbench.rigs.config import add_config_arguments

    parser.add_argument("--rig", required=True, help="registered rig, e.g. pybullet, net or synthetic")
    parser.add_argument("--out", type=Path, help="dataset folder to create")
    parser.add_argument("--episodes", type=int, help="episodes to keep (default: the rig's or its recipe's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", type=_csv, default=(), help="comma-separated objects (or mesh files)")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted recording into --out")
    parser.add_argument("--no-progress", dest="progress", action="store_false")
    _OWNERS.update(add_config_arguments(parser, rig_configs()))


def run(args) -> int:
    from graspbench.rigs import RecordRequest, resolve_rig
    from graspbench.rigs.config import config_from_args

    config = config_from_args(resolve_rig(args.rig), args, args.rig, _OWNERS)
    request = RecordRequest(
        out=args.out,
        episodes=args.episodes,
        seed=args.seed,
        objects=args.objects,
        resume=args.resume,
        progress=args.progress,
    )
    out = config.record(request)
    if out is not None:
        print(f"recorded {out}")
    return 0
