"""``graspbench tasks``: the benchmark tasks, or one task's stored splits on a dataset."""

from __future__ import annotations

import json

NAME = "tasks"
HELP = "list the benchmark tasks (or show one task's splits on a dataset)"


def add_arguments(parser) -> None:
    parser.add_argument("task", nargs="?", help="show this task (id, or a task .json file)")
    parser.add_argument("--data", help="with TASK: draw or load its stored splits on this dataset and summarise them")
    parser.add_argument("--json", action="store_true", help="print the task definitions as JSON")
    parser.add_argument("--all", action="store_true", help="also list the superseded (deprecated) task versions")


def _protocol(protocol) -> str:
    p = protocol.to_dict()
    return p.pop("kind") + " " + " ".join(f"{k}={v}" for k, v in p.items() if not isinstance(v, dict))


def run(args) -> int:
    from graspbench.harness.tasks import TASKS, get_task, reference_line, resolve_data, split_path

    tasks = [get_task(args.task)] if args.task else [t for t in TASKS.values() if args.all or not t.deprecated]
    if args.json:
        print(json.dumps([{**t.to_dict(), "id": t.id} for t in tasks], indent=1))
        return 0
    if args.task and args.data:
        task = tasks[0]
        episodes = task.select(resolve_data(task, args.data))
        splits = task.splits(episodes)
        print(
            f"{task.id} on {episodes.root}: {len(episodes)} episodes, {len(splits)} units "
            f"({splits.repeat.max() + 1} repeats), test fraction {splits.test_fraction():.3f}, "
            f"digest {splits.digest()}\nstored at {split_path(task, episodes)}"
        )
        return 0
    for t in tasks:
        old = " (superseded)" if t.deprecated else ""
        print(f"{t.id:<48} {t.dataset:<18} {t.main_score:<18} {_protocol(t.protocol)}{old}")
        if args.task:
            print(
                f"  selection {t.selection or 'all episodes'}; modalities {', '.join(t.modalities)}\n"
                f"  {t.description} (thesis {t.thesis})\n  {reference_line(t.id)}"
                + (f"\n  deprecated: {t.deprecated}" if t.deprecated else "")
            )
    return 0
