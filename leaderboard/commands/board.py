"""``graspbench leaderboard build|verify|keygen|rescore``: the site, checks of its records, keys, re-scoring."""

from __future__ import annotations

NAME = "leaderboard"
HELP = "build the leaderboard site (build), check its records (verify), make a signing key (keygen), re-score (rescore)"


def add_arguments(parser) -> None:
    sub = parser.add_subparsers(dest="action", required=True)
    build = sub.add_parser("build", help="render the static site from the records")
    build.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")
    build.add_argument("--out", required=True, help="site folder (replaced)")
    verify = sub.add_parser("verify", help="check every record's digests, signature, scores, task version and data")
    verify.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")
    verify.add_argument("--data", help="the dataset the records claim (checks its fingerprint)")
    verify.add_argument(
        "--rerun",
        action="store_true",
        help="also re-run each submission and check its main score reproduces within the protocol's noise",
    )
    keygen = sub.add_parser("keygen", help="write a new Ed25519 signing key and print its keys.json entry")
    keygen.add_argument("--out", required=True, help="private key file to create (PEM; keep it out of any repository)")
    rescore = sub.add_parser("rescore", help="score filed records again with today's metric set, and re-sign them")
    rescore.add_argument("--leaderboard", default="leaderboard", help="leaderboard folder (default ./leaderboard)")


def run(args) -> int:
    import json
    from pathlib import Path

    if args.action == "keygen":
        from leaderboard.signing import generate_key

        entry = generate_key(args.out)
        print(f"wrote {args.out}; add this entry to the leaderboard's keys.json to trust it:")
        print(json.dumps(entry, indent=1))
        return 0
    from leaderboard.site import build_site

    folder = Path(args.leaderboard)
    if args.action == "build":
        import sys

        from leaderboard.audit import signed_records

        kept, left_out = signed_records(folder)  # a page shows what verifies: an edited record is left out
        for line in left_out:
            print(f"left out: {line}", file=sys.stderr)
        print(build_site([record for _, record in kept], args.out))
        return 0
    if args.action == "rescore":
        from leaderboard.audit import rescore_leaderboard

        for line in rescore_leaderboard(folder):
            print(line)
        return 0
    from leaderboard.audit import verify_leaderboard

    problems, checked = verify_leaderboard(folder, data=args.data, rerun=args.rerun, report=True)
    for line in problems:
        print(line)
    for line in checked["other data"]:
        print(f"note: {line}")
    print(
        f"checked {checked['records']} records in {folder}: part digests, Ed25519 signatures against "
        f"{checked['keys']} trusted key(s), summaries recomputed with each record's metric version, task "
        f"versions{', dataset fingerprints' if checked['fingerprints'] else ''}"
        f"{', re-runs' if args.rerun else ''}: {len(problems)} problem(s)"
        + (
            f"; {len(checked['other data'])} on other data than the reference (not ranked)"
            if checked["other data"]
            else ""
        )
    )
    return 1 if problems else 0
