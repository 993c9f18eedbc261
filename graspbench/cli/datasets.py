"""``graspbench datasets``: the catalogue, with where each dataset comes from and whether it is here."""

from __future__ import annotations

import json

NAME = "datasets"
HELP = "list the catalogued datasets: source, size, recipe, and whether a copy is in the cache"


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print the catalogue entries as JSON")


def source_text(entry) -> str:
    if not entry.published:
        from graspbench.hub.download import reference_of

        recipe, rig = entry.recipe.get("recipe", "?"), entry.recipe.get("rig", "?")
        ref = reference_of(entry.id)
        pinned = f"; reference fingerprint {ref['fingerprint']}" if ref else ""
        return f"not published (--regenerate: recipe {recipe} on the {rig} rig{pinned})"
    if entry.fingerprint:
        return f"{_where(entry)} (fingerprint {entry.fingerprint})"
    return _where(entry)


def _where(entry) -> str:
    if "hub" in entry.source:
        return f"hf://{entry.source['hub']}@{entry.source.get('revision', 'main')}"
    return entry.source["url"]


def run(args) -> int:
    from graspbench.hub.catalogue import entries
    from graspbench.hub.download import cached_copy, reference_of

    catalogue = entries()
    if args.json:
        print(
            json.dumps(
                [
                    {**e.to_dict(), "id": e.id, "cached": str(cached_copy(e.id) or ""), "reference": reference_of(e.id)}
                    for e in catalogue.values()
                ],
                indent=1,
            )
        )
        return 0
    for entry in catalogue.values():
        here = cached_copy(entry.id)
        size = f"{entry.size_bytes / 1e6:.1f} MB" if entry.size_bytes else "size ?"
        print(
            f"{entry.id:<24} {entry.episodes or '?':>6} episodes  {size:<10} {entry.license:<10} "
            f"{'cached' if here else 'not here'}\n  {source_text(entry)}"
        )
    return 0
