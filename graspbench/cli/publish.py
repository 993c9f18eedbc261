"""``graspbench publish PATH --repo-id OWNER/NAME``: push a dataset and its card to the Hugging Face Hub."""

from __future__ import annotations

NAME = "publish"
HELP = "validate a dataset and upload it with its card to a Hugging Face Hub dataset repo"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="dataset root")
    parser.add_argument("--repo-id", required=True, help="Hub dataset repo, owner/name")
    parser.add_argument("--private", action="store_true")
    parser.add_argument("--message", default="graspbench publish", help="commit message")


def run(args) -> int:
    from graspbench.hub.publish import publish

    print(publish(args.path, args.repo_id, private=args.private, message=args.message))
    return 0
