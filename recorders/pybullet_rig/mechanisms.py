"""Which mechanism gives touch its information: the v4 physics on a slice, each mechanism switched off alone.

    python -m recorders.pybullet_rig.mechanisms [--recipe sim-hierarchy-v4] [--trials 40] [--cells 0-14]
        [--variants full,fixed-grip,fixed-object,none] [--repeats 5] [--workers 2]
        [--out docs/recipes/v4-mechanisms]

Phase one of the v4 physics (issue 38): before recording datasets, measure on the recipe's own
unselected trials (trial ``j`` of cell ``c`` is index ``j * n_cells + c``, as
:mod:`recorders.pybullet_rig.hold_rates`) whether touch now carries what the joints cannot. Each
**variant** re-runs the same trials with part of the recipe's ``[variation]`` switched off:

- ``full``: the recipe as it is;
- ``fixed-grip``: the grip set point at its range's middle for every trial;
- ``fixed-object``: friction, mass and centre of mass at their nominal values (the placement still varies);
- ``none``: no variation at all (v3's trials on v4's sensor);
- ``transmission`` (a candidate, asked for by name): the recipe plus a drive that delivers 60-100 %
  of the commanded torque (:class:`~recorders.pybullet_rig.variation.Variation`'s ``transmission``),
  unknown to the robot.

and from every run's stored contacts two images: the recipe's (foundation) pressure and v1-v3's
geometric share (``geometric image``), and two frame choices: the last frame before the lift (the
thesis' tasks) and the frames under load (hanging, and through the first 1.5 cm of the lift).

Per variant and feature set, balanced accuracy under stratified 5-fold cross-validation repeated
``--repeats`` times, the learner (logistic regression, RBF SVM, gradient boosting) picked by an
inner 3-fold search on the training folds only; then "touch only > joints + set point" tested
one-sided on the paired per-fold scores with Nadeau and Bengio's corrected variance
(:func:`graspbench.harness.statistics.greater`). The slice's trials are unbalanced (each cell's
own hold rate), which balanced accuracy allows for; a recording balances them per cell.

Writes ``<out>.json`` (every fold's score) and ``<out>.md`` (the table), and keeps every trial's
features in ``<cache>/mechanisms/<name of out>-rows-<variant>.json`` (megabytes; the cache is
``$GRASPBENCH_CACHE``, default ``~/.cache/graspbench``), which a rerun with the same ``--out``
scores again instead of simulating (delete them after changing the recipe).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from recorders.pybullet_rig import kernels
from recorders.pybullet_rig.recipes import Recipe, get_recipe

VARIANTS = ("full", "fixed-grip", "fixed-object", "none")
EXTRA_VARIANTS = ("transmission",)  # candidates not in the recipe yet: run with --variants
FEATURE_SETS = {
    # name: (blocks, what it stands for)
    "joints + set point": (("joints", "grip"), "the floor: what the robot already knows"),
    "joints": (("joints",), "the final joint angles alone (v3's floor)"),
    "object-grasp prior": (("cell",), "object, scale and strategy"),
    "pose": (("pose", "grip"), "the tracked object pose in the wrist frame, with the set point"),
    "touch only": (("touch",), "the final pre-lift image, foundation pressure"),
    "touch (geometric image)": (("touch_geometric",), "the same contacts shared by indentation (v1-v3)"),
    "touch + joints + set point": (("touch", "joints", "grip"), ""),
    "touch under load": (("touch", "touch_hang", "touch_lift"), "pre-lift, hanging and 1.5 cm into the lift"),
    "joints under load + set point": (("joints", "joints_hang", "joints_lift", "grip"), "the floor under load"),
    # Diagnostics, not floors or probes: what no sensor reads.
    "touch, unsaturated (diagnostic)": (("touch_unsaturated",), "the same contacts on a pad without a range"),
    "joints + set point + hidden physics (diagnostic)": (
        ("joints", "grip", "hidden"),
        "friction, mass, transmission, placement",
    ),
}


def variant_recipe(recipe: Recipe, variant: str) -> Recipe:
    v = recipe.variation
    if variant == "full" or v is None:
        return recipe
    if variant == "fixed-grip":
        mid = (v.grip[0] + v.grip[1]) / 2
        return dataclasses.replace(recipe, variation=dataclasses.replace(v, grip=(mid, mid)))
    if variant == "fixed-object":
        return dataclasses.replace(
            recipe, variation=dataclasses.replace(v, friction=(1.0, 1.0), mass=(1.0, 1.0), com_drop=0.0)
        )
    if variant == "none":
        return dataclasses.replace(recipe, variation=None)
    if variant == "transmission":
        return dataclasses.replace(recipe, variation=dataclasses.replace(v, transmission=(0.6, 1.0)))
    raise ValueError(f"unknown variant {variant!r}; known: {', '.join(VARIANTS + EXTRA_VARIANTS)}")


def _moments(tactile: dict, hand) -> np.ndarray:
    """Per pad: its force (N), centre of pressure (mm) and spread, (m00, cx, cy, mu20, mu02, mu11)."""
    from graspbench.features.moments import central_moments, raw_moments

    out = []
    for p in hand.pads:
        image = np.asarray(tactile[p.name], float)[None]
        out.append(np.concatenate([raw_moments(image, p.pitch_m)[0, :1], central_moments(image, p.pitch_m)[0]]))
    return np.concatenate(out)


def _features(result, recipe: Recipe, cell: int) -> dict:
    """One trial's feature blocks (None without contact or frames)."""
    from graspbench.features.pose import relative_pose
    from graspbench.sensing.tactile_model import contact_loads
    from recorders.pybullet_rig.sim_hand import hand_description

    if not result.contact or not result.frames or not result.frames[-1]:
        return {}
    hand = hand_description()
    last = result.frames[-1]
    geometric = dataclasses.replace(recipe.settings.tactile, pressure="indentation")
    rng = np.random.default_rng([result.meta.seed, 3])  # the geometric image's own noise
    images = geometric.render_all(
        hand.pads, contact_loads(result.felt[-1], hand.pads, geometric.skin_m, geometric), rng
    )
    open_range = dataclasses.replace(recipe.settings.tactile, saturation_kpa=1e6)
    unsaturated = open_range.render_all(
        hand.pads,
        contact_loads(result.felt[-1], hand.pads, open_range.skin_m, open_range),
        np.random.default_rng([result.meta.seed, 3]),
    )
    drawn = result.physics or {}
    hidden = [drawn.get(k, 1.0) for k in ("friction", "mass", "transmission")] + [
        drawn.get("com_drop", 0.0),
        drawn.get("yaw_deg", 0.0),
        drawn.get("tilt_deg", 0.0),
    ]
    hidden += list(drawn.get("offset_m", (0.0, 0.0)))
    blocks = {
        "joints": last["state"],
        "grip": np.array([result.physics.get("grip", 1.0)]),
        "pose": relative_pose(last["wrist_pose"][None], last["object_pose"][None])[0],
        "touch": _moments(last["tactile"], hand),
        "touch_geometric": _moments(dict(zip(hand.pad_names, images)), hand),
        "touch_unsaturated": _moments(dict(zip(hand.pad_names, unsaturated)), hand),
        "hidden": np.array(hidden, float),
        "cell": np.eye(len(recipe.combos))[cell],
    }
    for phase in ("hang", "lift"):
        frames = [f for f in result.load_frames if f.get("phase") == phase]
        frame = frames[-1] if frames else last  # an object dropped at once leaves none: the pre-lift frame
        blocks[f"touch_{phase}"] = _moments(frame["tactile"], hand)
        blocks[f"joints_{phase}"] = frame["state"]
    saturated = sum(
        int((np.asarray(v) >= p.range_kpa * 0.999).sum()) for p, v in zip(hand.pads, last["tactile"].values())
    )
    touched = sum(int((np.asarray(v) > 1.0).sum()) for v in last["tactile"].values())
    return {
        "blocks": {k: np.asarray(v, float).tolist() for k, v in blocks.items()},
        "label": int(result.meta.label == "stable"),
        "stage": result.meta.stage,
        "drift_m": result.meta.drift_m,
        "rotation_rad": result.meta.rotation_rad,
        "saturated": saturated,
        "touched": touched,
    }


def _one(recipe: Recipe, seed: int, index: int) -> tuple[int, dict]:
    from recorders.pybullet_rig import kernels
    from recorders.pybullet_rig.recorder import simulate

    kernels.require()
    return index, _features(simulate(recipe, seed, index), recipe, index % len(recipe.combos))


def run_variant(recipe: Recipe, indices: list[int], seed: int, workers: int) -> list[dict]:
    args = ([recipe] * len(indices), [seed] * len(indices), indices)
    with kernels.pins():
        if kernels.in_process(workers):
            results = [_one(*a) for a in zip(*args)]
        else:
            with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
                results = list(pool.map(_one, *args, chunksize=4))
    return [r for _, r in sorted(results) if r]


FAST_SETS = (
    "joints + set point",
    "touch only",
    "touch + joints + set point",
    "touch under load",
    "joints under load + set point",
)


def _fast_learner():
    from sklearn.ensemble import HistGradientBoostingClassifier

    # early stopping on a tenth of the training folds: 200 full rounds took 11-14 s a fit on 1,900
    # trials x 108 features here
    return HistGradientBoostingClassifier(class_weight="balanced", max_iter=200, early_stopping=True, random_state=0)


def _learner():
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import GridSearchCV, StratifiedKFold
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    pipe = Pipeline([("scale", StandardScaler()), ("model", LogisticRegression(max_iter=2000))])
    grid = [
        {"model": [LogisticRegression(max_iter=2000, class_weight="balanced")], "model__C": [0.1, 1.0]},
        {"model": [SVC(class_weight="balanced")], "model__C": [1.0, 10.0]},
        {"model": [HistGradientBoostingClassifier(class_weight="balanced", max_iter=150, random_state=0)]},
    ]
    return GridSearchCV(
        pipe, grid, scoring="balanced_accuracy", cv=StratifiedKFold(3, shuffle=True, random_state=0), n_jobs=2
    )


def score(rows: list[dict], repeats: int, fast: bool = False) -> dict[str, list[float]]:
    """Per feature set, the balanced accuracy of every outer fold (repeat-major), the same folds for all.

    ``fast``: the five sets of :data:`FAST_SETS` with gradient boosting alone (no inner search), for
    slices of thousands of trials."""
    from sklearn.base import clone
    from sklearn.metrics import balanced_accuracy_score
    from sklearn.model_selection import StratifiedKFold

    y = np.array([r["label"] for r in rows])
    sets = {k: v for k, v in FEATURE_SETS.items() if not fast or k in FAST_SETS}
    out: dict[str, list[float]] = {name: [] for name in sets}
    if len(np.unique(y)) < 2 or min(np.bincount(y)) < 10:
        return out
    matrices = {
        name: np.column_stack([np.array([r["blocks"][b] for r in rows]) for b in blocks])
        for name, (blocks, _) in sets.items()
    }
    for rep in range(repeats):
        for train, test in StratifiedKFold(5, shuffle=True, random_state=rep).split(y, y):
            for name, X in matrices.items():
                model = clone(_fast_learner() if fast else _learner()).fit(X[train], y[train])
                out[name].append(float(balanced_accuracy_score(y[test], model.predict(X[test]))))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", default="sim-hierarchy-v4")
    ap.add_argument("--trials", type=int, default=40, help="trials per cell")
    ap.add_argument(
        "--cells", default="0-14", help="cells (indices into the recipe's combinations), e.g. 0-14 or 0,3,7"
    )
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/recipes/v4-mechanisms")
    ap.add_argument("--fast", action="store_true", help="five feature sets, gradient boosting alone (large slices)")
    args = ap.parse_args(argv)
    from graspbench.harness.statistics import greater

    recipe = get_recipe(args.recipe)
    cells = _cells(args.cells, len(recipe.combos))
    n = len(recipe.combos)
    indices = [j * n + c for c in cells for j in range(args.trials)]
    report: dict = {
        "fast": args.fast,
        "recipe": recipe.id,
        "trials_per_cell": args.trials,
        "cells": cells,
        "repeats": args.repeats,
        "cpu": _cpu(),
        "variants": {},
    }
    for variant in args.variants.split(","):
        t0 = time.perf_counter()
        cache = _cache_dir() / f"{Path(args.out).name}-rows-{variant}.json"
        if cache.exists():  # the same recipe, cells and trials simulated before: score them again
            stored = json.loads(cache.read_text())
            rows, sim_s = stored["rows"], stored["simulate_s"]
        else:
            rows = run_variant(variant_recipe(recipe, variant), indices, args.seed, args.workers)
            sim_s = time.perf_counter() - t0
            cache.parent.mkdir(parents=True, exist_ok=True)
            cache.write_text(json.dumps({"recipe": recipe.id, "indices": indices, "simulate_s": sim_s, "rows": rows}))
        scores = score(rows, args.repeats, args.fast)
        labels = [r["label"] for r in rows]
        entry = {
            "trials": len(indices),
            "with_contact": len(rows),
            "stable": int(sum(labels)),
            "saturated_fraction": sum(r["saturated"] for r in rows) / max(1, sum(r["touched"] for r in rows)),
            "simulate_s": round(sim_s, 1),
            "scores": scores,
        }
        if scores["touch only"]:
            c = greater(
                np.array(scores["touch only"]),
                np.array(scores["joints + set point"]),
                test_fraction=0.2,
                claim="touch only > joints + set point",
            )
            entry["touch_vs_joints"] = {
                "diff": c.diff,
                "low": c.low,
                "high": c.high,
                "verdict": c.verdict,
                "mdd": c.mdd(),
            }
        report["variants"][variant] = entry
        print(
            f"{variant}: {len(rows)} trials with contact, {sum(labels)} stable, simulated in {sim_s:.0f} s", flush=True
        )
        for name, vals in scores.items():
            print(f"  {name:32s} {np.mean(vals):.3f}" if vals else f"  {name:32s} -", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(report, indent=1) + "\n")
    out.with_suffix(".md").write_text(page(report))
    print(f"wrote {out.with_suffix('.md')} and {out.with_suffix('.json')}")
    return 0


def _cache_dir() -> Path:
    import os

    return Path(os.environ.get("GRASPBENCH_CACHE", Path.home() / ".cache" / "graspbench")) / "mechanisms"


def _cpu() -> str:
    import platform

    for line in Path("/proc/cpuinfo").read_text().splitlines() if Path("/proc/cpuinfo").exists() else []:
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor()


def _cells(spec: str, n: int) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        a, _, b = part.partition("-")
        out.extend(range(int(a), int(b) + 1) if b else [int(a)])
    bad = [c for c in out if not 0 <= c < n]
    if bad:
        raise SystemExit(f"--cells: {bad[0]} is not a cell of the recipe (0-{n - 1})")
    return out


def page(report: dict) -> str:
    variants = list(report["variants"])
    lines = [
        f"# Which mechanism gives touch its information ({report['recipe']}, a slice)",
        "",
        f"Made by `python -m recorders.pybullet_rig.mechanisms --recipe {report['recipe']} --trials "
        f"{report['trials_per_cell']} --cells {_span(report['cells'])} --repeats {report['repeats']}"
        f"{' --fast' if report.get('fast') else ''} --variants {','.join(variants)}` on "
        f"{report['cpu'] or 'this machine'}. Each cell's own "
        "unselected trials (not balanced; the score is balanced accuracy), stratified 5-fold cross-validation "
        "repeated, "
        + ("gradient boosting alone. " if report.get("fast") else "the learner chosen on the training folds. ")
        + "Columns: the variants (each re-runs the same trials with one mechanism off, or a candidate "
        "mechanism added).",
        "",
        "| feature set | " + " | ".join(variants) + " |",
        "|---|" + "---|" * len(variants),
        # balanced accuracy gives any constant prediction 0.5 whatever the hold rate: the majority floor
        "| majority class (floor, by construction of balanced accuracy) | "
        + " | ".join(["0.500"] * len(variants))
        + " |",
    ]
    for name, (_, what) in FEATURE_SETS.items():
        if report.get("fast") and name not in FAST_SETS:
            continue
        cells = []
        for v in variants:
            vals = report["variants"][v]["scores"].get(name, [])
            cells.append(f"{np.mean(vals):.3f} ± {np.std(vals):.3f}" if vals else "-")
        lines.append(f"| {name}{' (' + what + ')' if what else ''} | " + " | ".join(cells) + " |")
    lines += ["", "| | " + " | ".join(variants) + " |", "|---|" + "---|" * len(variants)]
    for key, label in (
        ("with_contact", "trials with contact"),
        ("stable", "stable"),
        ("saturated_fraction", "touched texels at saturation (pre-lift frame)"),
        ("simulate_s", "simulation time (s)"),
    ):
        vals = [report["variants"][v][key] for v in variants]
        lines.append(
            f"| {label} | " + " | ".join(f"{x:.3f}" if isinstance(x, float) and x < 1 else str(x) for x in vals) + " |"
        )
    rows = []
    for v in variants:
        c = report["variants"][v].get("touch_vs_joints")
        bounds = (
            f"bounds {c['low']:+.3f} / {c['high']:+.3f}" if c and "high" in c else f"bound {c['low']:+.3f}" if c else ""
        )
        rows.append(f"{c['diff']:+.3f}, {bounds}, MDD {c['mdd']:.3f}: {c['verdict']}" if c else "-")
    lines.append("| touch only - (joints + set point), one-sided 95 % (corrected) | " + " | ".join(rows) + " |")
    return "\n".join(lines) + "\n"


def _span(cells: list[int]) -> str:
    return f"{cells[0]}-{cells[-1]}" if cells == list(range(cells[0], cells[-1] + 1)) else ",".join(map(str, cells))


if __name__ == "__main__":
    raise SystemExit(main())
