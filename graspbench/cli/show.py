"""``graspbench show PATH --episode N | --summary``: pictures of a dataset, written as PNG or SVG."""

from __future__ import annotations

NAME = "show"
HELP = "draw one episode (tactile images over time, joints, poses) or the dataset's hand-position summary"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="dataset root or catalogue name")
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--episode", type=int, metavar="N", help="episode index to draw")
    what.add_argument(
        "--summary", action="store_true", help="hand positions relative to the object, stable vs unstable"
    )
    parser.add_argument("--out", help="image file (.png or .svg; default: episode-N.png or summary.png here)")


def run(args) -> int:
    from graspbench.data.figures import episode_figure, summary_figure
    from graspbench.hub.resolve import load

    ds = load(args.path)
    if args.summary:
        print(summary_figure(ds, args.out or "summary.png"))
    else:
        print(episode_figure(ds, args.episode, args.out or f"episode-{args.episode}.png"))
    return 0
