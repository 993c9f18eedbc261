"""``graspbench validate PATH``: check a dataset against the schema without changing it."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

NAME = "validate"
HELP = "check a dataset against the grasp-episode schema (read-only); exit 1 on any problem"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="dataset root (folder with meta/ and data/)")
    parser.add_argument("--max-problems", type=int, default=50, help="stop listing after this many (default 50)")


def run(args) -> int:
    from graspbench.data.validate import iter_problems

    count = 0
    for problem in iter_problems(args.path):
        count += 1
        if count <= args.max_problems:
            # a problem names its file relative to the dataset ("." the dataset itself)
            print(str(dataclasses.replace(problem, file=str(Path(args.path) / problem.file))), file=sys.stderr)
    if count:
        more = f" (first {args.max_problems} shown)" if count > args.max_problems else ""
        print(f"{args.path}: {count} problem(s){more}", file=sys.stderr)
        return 1
    print(f"{args.path}: valid")
    return 0
