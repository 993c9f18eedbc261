"""Entry point of the ``graspbench`` console script.

A subcommand is a module exposing ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) ->
int``: the core's own are the modules of this package in :data:`SUBCOMMANDS`; the other rooms add
theirs through the entry-point group ``graspbench.commands`` (``submit`` and ``leaderboard`` from
``leaderboard``, ``reproduce`` and ``operate`` from ``experiments``), so the core never imports
them by name. A command name taken twice is an error. Bad input surfaces as a
:class:`~graspbench.errors.GraspbenchError`, printed as one line with exit status 2 instead of a
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys

from graspbench.errors import GraspbenchError, RegistryError
from graspbench.utils.plugins import origin, registered

SUBCOMMANDS = (
    "info",
    "datasets",
    "download",
    "show",
    "validate",
    "record",
    "publish",
    "check",
    "predictors",
    "tasks",
    "evaluate",
    "compare",
    "plot",
)
COMMAND_GROUP = "graspbench.commands"


def commands() -> dict:
    """Every subcommand module by name: the core's, then those registered by the other rooms."""
    found = {name: importlib.import_module(f"graspbench.cli.{name}") for name in SUBCOMMANDS}
    for name, ep in registered(COMMAND_GROUP, "command").items():
        if name in found:
            raise RegistryError(
                f"command name collision: {name!r} is a graspbench command and is registered by {origin(ep)}"
            )
        try:
            found[name] = ep.load()
        except Exception as exc:  # someone else's package: report it, do not crash every command
            raise RegistryError(f"command {name!r}: loading {ep.value} failed ({type(exc).__name__}: {exc})") from exc
    return found


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="graspbench",
        description="Grasp stability datasets, predictors and benchmarks.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module in commands().items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def _version() -> str:
    from graspbench.version import __version__

    return __version__


def main(argv: list[str] | None = None) -> int:
    try:
        parser = build_parser()
    except GraspbenchError as exc:  # a broken or colliding command plug-in
        print(f"graspbench: error: {exc}", file=sys.stderr)
        return 2
    args = parser.parse_args(argv)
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
