"""``graspbench download NAME|REPO_ID|URL``: fetch a dataset (or regenerate it) into a checked local copy."""

from __future__ import annotations

NAME = "download"
HELP = "download a dataset by catalogue name, Hub repo id or archive URL (or --regenerate it from its recipe)"


def add_arguments(parser) -> None:
    parser.add_argument("spec", metavar="NAME|REPO_ID|URL", help="catalogue name, owner/name on the Hub, or a URL")
    parser.add_argument("--revision", help="Hub branch, tag or commit (default: the catalogue's pin, else main)")
    parser.add_argument("--to", help="put the dataset in this folder instead of the cache")
    parser.add_argument(
        "--regenerate",
        action="store_true",
        help="record the catalogued dataset locally from its recipe instead of downloading it",
    )
    parser.add_argument("--workers", type=int, default=2, help="simulation workers for --regenerate")
    parser.add_argument("--no-progress", dest="progress", action="store_false")


def run(args) -> int:
    from graspbench.hub.download import download

    path = download(
        args.spec,
        revision=args.revision,
        to=args.to,
        regenerate=args.regenerate,
        workers=args.workers,
        progress=args.progress,
    )
    print(path)
    return 0
