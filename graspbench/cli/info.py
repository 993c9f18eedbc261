"""``graspbench info PATH|NAME``: what a dataset holds; for a catalogue name, its entry too (downloaded or not)."""

from __future__ import annotations

import json

import numpy as np

NAME = "info"
HELP = "summarise a dataset: episodes, frames, objects, label balance, hand"


def add_arguments(parser) -> None:
    parser.add_argument("path", help="dataset root (folder with meta/ and data/), or a catalogue name")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def summarise(ds) -> dict:
    eps = ds.episodes
    labels = eps["label"].value_counts().to_dict()
    return {
        "path": str(ds.root),
        "episodes": int(len(ds)),
        "frames": int(ds.lengths.sum()),
        "frames_per_episode": {
            "min": int(ds.lengths.min()),
            "mean": float(np.mean(ds.lengths)),
            "max": int(ds.lengths.max()),
        },
        "fps": ds.fps,
        "labels": {k: int(v) for k, v in sorted(labels.items())},
        "objects": {k: int(v) for k, v in eps["object_id"].value_counts().sort_index().items()},
        "strategies": {k: int(v) for k, v in eps["strategy"].value_counts().sort_index().items()},
        "labels_by_object": _balance(eps, "object_id"),
        "labels_by_strategy": _balance(eps, "strategy"),
        "rigs": sorted(eps["rig"].unique().tolist()),
        "saturation": saturation(ds),
        "optional_fields": list(ds.optional_fields),
        "hand": {
            "name": ds.hand.name,
            "joints": list(ds.hand.joint_names),
            "pads": {p.name: f"{p.rows}x{p.cols} @ {p.pitch_m * 1000:g} mm, {p.range_kpa:g} kPa" for p in ds.hand.pads},
            "urdf": ds.hand.urdf,
        },
    }


TOUCHED_KPA = 1.0  # a texel reading above this is touched (the rig's noise is 0.3 kPa)


def saturation(ds) -> dict:
    """Of the touched texels of every final (pre-lift) frame, how many read the pad's full range.

    A saturated texel says only "at least the range": where many are, the image has lost the force
    it should carry (issue 38's goal for v4: at most 1 %)."""
    touched = saturated = 0
    if "tactile" not in ds.modalities:  # a blind copy without touch
        return {"touched": 0, "saturated": 0, "fraction": 0.0}
    for pad, images in ds.tactile().items():
        top = next(p.range_kpa for p in ds.hand.pads if p.name == pad)
        touched += int((images > TOUCHED_KPA).sum())
        saturated += int((images >= top * (1 - 1e-6)).sum())
    return {"touched": touched, "saturated": saturated, "fraction": saturated / touched if touched else 0.0}


def _balance(eps, column: str) -> dict[str, dict[str, int]]:
    """Label counts within each value of ``column``: the balance a recipe promises per object or strategy."""
    table = eps.groupby(column)["label"].value_counts().unstack(fill_value=0)
    return {str(k): {str(label): int(n) for label, n in row.items()} for k, row in table.sort_index().iterrows()}


def _with_balance(counts: dict[str, int], balance: dict[str, dict[str, int]]) -> str:
    def split(key):
        labels = balance.get(key, {})
        return "/".join(str(labels.get(k, 0)) for k in ("stable", "unstable"))

    return ", ".join(f"{k} {v} ({split(k)})" for k, v in counts.items())


def _entry(args) -> int | None:
    """Describe a catalogued dataset that is not (yet) here; None when ``path`` is a folder or cached."""
    from pathlib import Path

    from graspbench.cli.datasets import source_text
    from graspbench.harness.tasks import all_tasks
    from graspbench.hub.catalogue import find_entry
    from graspbench.hub.download import cached_copy

    entry = None if Path(args.path).is_dir() else find_entry(args.path)
    if entry is None or cached_copy(entry.id):
        return None
    if args.json:
        print(json.dumps({**entry.to_dict(), "id": entry.id, "cached": ""}, indent=2))
        return 0
    how = f"`graspbench download {entry.id}" + ("`" if entry.published else " --regenerate --workers 2`")
    readers = sorted(t.name for t in all_tasks().values() if t.dataset == entry.id and not t.deprecated)
    if readers:
        how += f"; read by {len(readers)} task(s): {', '.join(readers[:3])}{', ...' if len(readers) > 3 else ''}"
    elif entry.name == "sim-hierarchy":
        how += "; no current task reads it: today's tasks read sim-hierarchy-v3"
    print(
        f"dataset   {entry.id} (not downloaded; {how})\n"
        f"source    {source_text(entry)}\nepisodes  {entry.episodes or '?'}\nlicence   {entry.license}\n"
        f"recipe    {entry.recipe or 'none'}\n\n{entry.description}"
    )
    return 0


def run(args) -> int:
    from graspbench.hub.resolve import load

    described = _entry(args)
    if described is not None:
        return described
    summary = summarise(load(args.path))
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"dataset   {summary['path']}")
    print(
        f"episodes  {summary['episodes']}  frames {summary['frames']}  "
        f"(per episode {summary['frames_per_episode']['min']}-{summary['frames_per_episode']['max']}, "
        f"{summary['fps']:g} fps)"
    )
    total = max(summary["episodes"], 1)
    print("labels    " + ", ".join(f"{k} {v} ({100 * v / total:.1f}%)" for k, v in summary["labels"].items()))
    print("objects   " + _with_balance(summary["objects"], summary["labels_by_object"]) + "  (stable/unstable)")
    print("strategy  " + _with_balance(summary["strategies"], summary["labels_by_strategy"]))
    print("rigs      " + ", ".join(summary["rigs"]))
    sat = summary["saturation"]
    print(
        f"touch     {sat['touched']} touched texels in the final frames, {sat['saturated']} at saturation "
        f"({100 * sat['fraction']:.1f}%)"
    )
    if summary["optional_fields"]:
        print("fields    also " + ", ".join(summary["optional_fields"]))
    hand = summary["hand"]
    print(f"hand      {hand['name']}: {len(hand['joints'])} joints ({', '.join(hand['joints'])})")
    for pad, desc in hand["pads"].items():
        print(f"  pad     {pad}: {desc}")
    return 0
