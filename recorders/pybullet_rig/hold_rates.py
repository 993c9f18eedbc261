"""How often a recipe's grasps hold, per object x scale x strategy cell, with intervals.

    python -m recorders.pybullet_rig.hold_rates --recipe sim-hierarchy-v3 --trials 40 [--seed 0]
        [--workers 2] [--cells 0,1,...] [--perturb 1e-9] [--out docs/recipes/hold-rates-sim-hierarchy-v3.md]

Every cell's trials are the recipe's own, unselected: trial ``j`` of cell ``c`` is the recording's
trial index ``j * n_cells + c`` (a recipe cycles through its cells), so a cell's counts do not
depend on which other cells are measured, and the same seed gives the same table. A trial whose
hand never touched the object is counted apart (a recording skips it). The interval is Wilson's
95 % score interval of the hold rate among trials with contact.

This is what choosing a recipe's physics rests on: a cell that almost never (or almost always)
holds cannot be balanced, and there the outcome follows the object rather than the grasp.

**The chaos ceiling** (``--perturb M``): every trial runs a second time with its planned wrist moved
by M metres along x (1e-9: far below any sensor, far above float64's rounding), and a cell counts
the trials whose outcome (stable, unstable, no contact) flips. A trial that flips is one whose
label rounding decides. Treat the two runs as two draws of what varies from trial to trial below
anything the sensors can see (an assumption: the perturbation stands for that variation, and a
predictor's inputs carry nothing of it): a trial whose minority outcome has probability q flips
with 2q(1-q) <= 2q and is predicted right with at most 1 - q, so if a fraction F of trials flip, no
predictor's expected accuracy on them exceeds 1 - F/2 (a loose bound: Jensen gives the mean q at
least (1 - sqrt(1 - 2F))/2). F is over every unselected trial, those without contact too; a
recording keeps the trials with contact, balanced, so its test accuracy is bounded only roughly.
Beside it, each trial's outcome margin: 1 - max(drift / max drift, rotation / max rotation) from
the episode's ``drift_m`` and ``rotation_rad`` (negative: it slipped or turned past a threshold;
-1 twice past it, or dropped), whose median over the flipped trials shows where they sit.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from graspbench.harness.statistics import wilson
from recorders.pybullet_rig import kernels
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

    flips: int = -1  # trials whose outcome flipped under the perturbation (-1: not measured)
    flip_margin: float = float("nan")  # median outcome margin of the flipped trials

    @property
    def rate(self) -> float:
        return self.stable / self.contact if self.contact else float("nan")


def margin(drift_m: float, rotation_rad: float, recipe: Recipe) -> float:
    """How far a trial stayed inside the outcome test's thresholds, in units of them: 1 did not move,
    0 at a threshold, -1 twice past it, or dropped (where the episode stores no drift, 1e3)."""
    test = recipe.settings.outcome
    used = max(drift_m / test.max_drift_m, rotation_rad / np.deg2rad(test.max_rotation_deg))
    return float(np.clip(1.0 - used, -1.0, 1.0))


def _outcome(result) -> str:
    return result.meta.label if result.contact else "no contact"


def _one(recipe: Recipe, seed: int, index: int, perturb_m: float = 0.0) -> tuple:
    """Trial ``index``: (index, contact, stable, flipped, margin); flipped is None without ``perturb_m``."""
    from recorders.pybullet_rig import kernels
    from recorders.pybullet_rig.recorder import simulate

    kernels.require()
    result = simulate(recipe, seed, index)
    flipped = None
    if perturb_m:
        flipped = _outcome(simulate(recipe, seed, index, perturb_m=perturb_m)) != _outcome(result)
    m = margin(result.meta.drift_m, result.meta.rotation_rad, recipe)
    return index, bool(result.contact), result.meta.label == "stable", flipped, m


def hold_rates(
    recipe: Recipe,
    trials: int,
    seed: int = 0,
    *,
    workers: int = 2,
    cells: list[int] | None = None,
    perturb_m: float = 0.0,
) -> list[CellRate]:
    """The hold rate of every cell (or of ``cells``, indices into ``recipe.combos``), and with
    ``perturb_m`` how many of its trials flip under that perturbation."""
    n = len(recipe.combos)
    chosen = list(range(n)) if cells is None else list(cells)
    indices = [j * n + c for c in chosen for j in range(trials)]
    args = ([recipe] * len(indices), [seed] * len(indices), indices, [perturb_m] * len(indices))
    with kernels.pins():
        if not kernels.in_process(workers):
            with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
                results = list(pool.map(_one, *args, chunksize=4))
        else:
            results = [_one(*a) for a in zip(*args)]
    by_cell: dict[int, list[tuple]] = {c: [] for c in chosen}
    for index, *rest in results:
        by_cell[index % n].append(rest)
    out = []
    for c in chosen:
        name, scale, strategy = recipe.combos[c]
        runs = by_cell[c]
        touched = sum(contact for contact, *_ in runs)
        held = sum(contact and stable for contact, stable, *_ in runs)
        low, high = wilson(held, touched) if touched else (float("nan"), float("nan"))
        flipped = [m for _, _, f, m in runs if f]
        flips = len(flipped) if perturb_m else -1
        med = float(np.median(flipped)) if flipped else float("nan")
        out.append(CellRate(name, scale, strategy, len(runs), touched, held, low, high, flips, med))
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


def chaos_table(recipe: Recipe, rows: list[CellRate], trials: int, seed: int, perturb_m: float) -> str:
    """The chaos ceiling per cell (``--perturb``): flips, their interval, and the ceiling they imply."""
    test = recipe.settings.outcome
    lines = [
        f"# The chaos ceiling of {recipe.id}",
        "",
        f"`python -m recorders.pybullet_rig.hold_rates --recipe {recipe.id} --trials {trials} --seed {seed} "
        f"--perturb {perturb_m:g}`: each of {trials} unselected trials per cell run again with its planned "
        f"wrist moved by {perturb_m:g} m along x; a flip is an outcome (stable, unstable, no contact) that "
        "changes. Wilson 95 % interval; the ceiling 1 - F/2 bounds any predictor's expected accuracy on the "
        "cell's trials (recorders/pybullet_rig/hold_rates.py says why); margin: the median outcome margin of "
        f"the flipped trials (1 - max(drift / {test.max_drift_m * 100:g} cm, rotation / "
        f"{test.max_rotation_deg:g} deg), clipped to [-1, 1]: 0 is a threshold, -1 twice past one or dropped).",
        "",
        "| object | scale | strategy | trials | flips | flip rate | 95 % interval | ceiling | margin of flips |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        low, high = wilson(r.flips, r.trials)
        where = "—" if np.isnan(r.flip_margin) else f"{r.flip_margin:+.3f}"
        lines.append(
            f"| {r.object} | {r.scale:.2f} | {r.strategy} | {r.trials} | {r.flips} | {r.flips / r.trials:.2f} | "
            f"[{low:.2f}, {high:.2f}] | {1 - r.flips / r.trials / 2:.3f} | {where} |"
        )
    flips, total = sum(r.flips for r in rows), sum(r.trials for r in rows)
    low, high = wilson(flips, total)
    lines += [
        "",
        f"All cells: {flips} of {total} trials flip ({flips / total:.1%}, [{low:.1%}, {high:.1%}]); "
        f"the recipe's accuracy ceiling is {1 - flips / total / 2:.3f} "
        f"(at most {1 - low / 2:.3f} at the interval's low end). "
        f"{sum(r.flips / r.trials > 0.1 for r in rows)} of {len(rows)} cells flip in more than 10 % of their trials.",
    ]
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
    parser.add_argument(
        "--perturb",
        type=float,
        default=0.0,
        metavar="M",
        help="the chaos ceiling: rerun each trial with the wrist moved by M metres",
    )
    parser.add_argument("--out", type=Path, help="also write the table (.md) and its rows (.json next to it)")
    args = parser.parse_args(argv)
    recipe = get_recipe(args.recipe)
    cells = [int(c) for c in args.cells.split(",")] if args.cells else None
    rows = hold_rates(recipe, args.trials, args.seed, workers=args.workers, cells=cells, perturb_m=args.perturb)
    if args.perturb:
        text = chaos_table(recipe, rows, args.trials, args.seed, args.perturb)
    else:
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
                    **({"perturb_m": args.perturb} if args.perturb else {}),
                    "cells": [
                        {**asdict(r), "rate": r.rate}
                        if args.perturb
                        else {
                            k: v for k, v in {**asdict(r), "rate": r.rate}.items() if k not in ("flips", "flip_margin")
                        }
                        for r in rows
                    ],
                },
                indent=1,
            )
            + "\n"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
