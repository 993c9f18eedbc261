"""``graspbench leaderboard build|verify``: the static leaderboard site, and checks of its records."""

from __future__ import annotations

NAME = "leaderboard"
HELP = "build the leaderboard site from records (build), or check their digests, tasks and data (verify)"


def add_arguments(parser) -> None:
    sub = parser.add_subparsers(dest="action", required=True)
    build = sub.add_parser("build", help="render the static site from the records")
    build.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")
    build.add_argument("--out", required=True, help="site folder (replaced)")
    verify = sub.add_parser("verify", help="recompute every record's digests; check task versions and datasets")
    verify.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")
    verify.add_argument("--data", help="the dataset the records claim (checks its fingerprint)")
    verify.add_argument(
        "--rerun",
        action="store_true",
        help="also re-run each submission and check its main score reproduces within the protocol's noise",
    )


def run(args) -> int:
    from pathlib import Path

    from leaderboard.site import build_site, records_in

    records_dir = Path(args.leaderboard) / "records"
    if args.action == "build":
        print(build_site(records_in(records_dir), args.out))
        return 0
    from leaderboard.audit import verify_leaderboard

    problems = verify_leaderboard(Path(args.leaderboard), data=args.data, rerun=args.rerun)
    for line in problems:
        print(line)
    return 1 if problems else 0
