"""Entry point of the ``graspbench`` console script.

Subcommands are modules of this package exposing ``NAME``, ``HELP``, ``add_arguments(parser)`` and
``run(args) -> int``; bad input surfaces as a :class:`~graspbench.errors.GraspbenchError`, printed
as one line with exit status 2 instead of a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys

from graspbench.errors import GraspbenchError

SUBCOMMANDS = ("info", "datasets", "download", "show", "validate", "record", "publish", "check", "predictors", "tasks",
               "evaluate", "compare", "plot", "submit", "leaderboard", "demo", "operate", "reproduce")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="graspbench",
        description="Grasp stability datasets, predictors and benchmarks.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMANDS:
        module = importlib.import_module(f"graspbench.cli.{name}")
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def _version() -> str:
    from graspbench import __version__

    return __version__


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s")
    try:
        return int(args._run(args) or 0)
    except GraspbenchError as exc:
        print(f"graspbench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"graspbench {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `graspbench info ... | head`: the reader left, nothing went wrong here
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
