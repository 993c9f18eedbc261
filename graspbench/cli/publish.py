"""``graspbench publish PATH --repo-id OWNER/NAME | --archive OUT.tar.gz``: a dataset to the Hub, or to an archive."""

from __future__ import annotations

NAME = "publish"
HELP = "validate a dataset and upload it with its card to a Hub dataset repo, or write its canonical archive"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="dataset root")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--repo-id", help="Hub dataset repo, owner/name")
    where.add_argument("--archive", help="write the canonical .tar.gz (for an HTTP mirror) and print its checksum")
    parser.add_argument("--id", dest="dataset_id", help="--archive: the catalogue id (the folder name inside)")
    parser.add_argument("--private", action="store_true")
    parser.add_argument("--message", default="graspbench publish", help="commit message")


def run(args) -> int:
    import json

    if args.archive:
        from graspbench.hub.publish import publish_archive

        print(json.dumps(publish_archive(args.path, args.archive, dataset_id=args.dataset_id), indent=1))
        return 0
    from graspbench.hub.publish import publish

    print(publish(args.path, args.repo_id, private=args.private, message=args.message))
    return 0
