"""How often a recipe's grasps hold, per object x scale x strategy cell, with intervals.

    python -m recorders.pybullet_rig.hold_rates --recipe sim-hierarchy-v3 --trials 40 [--seed 0]
        [--workers 2] [--cells 0,1,...] [--out docs/recipes/hold-rates-sim-hierarchy-v3.md]

Every cell's trials are the recipe's own, unselected: trial ``j`` of cell ``c`` is the recording's
trial index ``j * n_cells + c`` (a recipe cycles through its cells), so a cell's counts do not
depend on which other cells are measured, and the same seed gives the same table. A trial whose
hand never touched the object is counted apart (a recording skips it). The interval is Wilson's
95 % score interval of the hold rate among trials with contact.

This is what choosing a recipe's physics rests on: a cell that almost never (or almost always)
holds cannot be balanced, and there the outcome follows the object rather than the grasp.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path

from graspbench.harness.statistics import wilson
from recorders.pybullet_rig.recipes import Recipe, get_recipe


@dataclass(frozen=True)
class CellRate:
    """One cell's counts: trials run, trials with contact, stable among them, and the interval."""

    object: str
    scale: float
    strategy: str
    trials: int
    contact: int
    stable: int
    low: float
    high: float

    @property
    def rate(self) -> float:
        return self.stable / self.contact if self.contact else float("nan")


def _one(recipe: Recipe, seed: int, index: int) -> tuple[int, bool, bool]:
    from recorders.pybullet_rig.recorder import simulate

    result = simulate(recipe, seed, index)
    return index, bool(result.contact), result.meta.label == "stable"


def hold_rates(
    recipe: Recipe, trials: int, seed: int = 0, *, workers: int = 2, cells: list[int] | None = None
) -> list[CellRate]:
    """The hold rate of every cell (or of ``cells``, indices into ``recipe.combos``)."""
    n = len(recipe.combos)
    chosen = list(range(n)) if cells is None else list(cells)
    indices = [j * n + c for c in chosen for j in range(trials)]
    if workers > 1:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            results = list(pool.map(_one, [recipe] * len(indices), [seed] * len(indices), indices, chunksize=4))
    else:
        results = [_one(recipe, seed, i) for i in indices]
    by_cell: dict[int, list[tuple[bool, bool]]] = {c: [] for c in chosen}
    for index, contact, stable in results:
        by_cell[index % n].append((contact, stable))
    out = []
    for c in chosen:
        name, scale, strategy = recipe.combos[c]
        runs = by_cell[c]
        touched = sum(contact for contact, _ in runs)
        held = sum(contact and stable for contact, stable in runs)
        low, high = wilson(held, touched) if touched else (float("nan"), float("nan"))
        out.append(CellRate(name, scale, strategy, len(runs), touched, held, low, high))
    return out


def table(recipe: Recipe, rows: list[CellRate], trials: int, seed: int) -> str:
    """The Markdown table the command prints (and ``--out`` writes)."""
    lines = [
        f"# Hold rates of {recipe.id}",
        "",
        f"`python -m recorders.pybullet_rig.hold_rates --recipe {recipe.id} --trials {trials} --seed {seed}`: "
        f"{trials} unselected trials per object x scale x strategy cell; hold rate among trials with contact, "
        "Wilson 95 % interval.",
        "",
        "| object | scale | strategy | trials | contact | stable | hold rate | 95 % interval |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.object} | {r.scale:.2f} | {r.strategy} | {r.trials} | {r.contact} | {r.stable} | "
            f"{r.rate:.2f} | [{r.low:.2f}, {r.high:.2f}] |"
        )
    inside = [r for r in rows if 0.2 <= r.rate <= 0.8]
    lines += ["", f"{len(inside)} of {len(rows)} cells hold in 20-80 % of their trials."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m recorders.pybullet_rig.hold_rates", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--recipe", required=True, help="shipped recipe name or id, or a recipe .toml file")
    parser.add_argument("--trials", type=int, default=40, help="trials per cell (default 40)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cells", help="comma-separated cell indices (default every cell)")
    parser.add_argument("--out", type=Path, help="also write the table (.md) and its rows (.json next to it)")
    args = parser.parse_args(argv)
    recipe = get_recipe(args.recipe)
    cells = [int(c) for c in args.cells.split(",")] if args.cells else None
    rows = hold_rates(recipe, args.trials, args.seed, workers=args.workers, cells=cells)
    text = table(recipe, rows, args.trials, args.seed)
    print(text, end="")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        args.out.with_suffix(".json").write_text(
            json.dumps(
                {
                    "recipe": recipe.id,
                    "trials": args.trials,
                    "seed": args.seed,
                    "cells": [{**asdict(r), "rate": r.rate} for r in rows],
                },
                indent=1,
            )
            + "\n"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
