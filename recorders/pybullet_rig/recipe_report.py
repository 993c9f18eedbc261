"""``python -m recorders.pybullet_rig.recipe_report``: the recipes' label balance and sim-planner's table 3.11.

Reads recordings of the shipped recipes (one folder per recipe id or name under ``--datasets``),
validates each, and writes ``README.md`` and ``recipes.json`` to ``--out``:

- per recipe: episodes, trials run, the recording's wall time (from ``--times``, lines
  ``NAME rc=0 seconds=S`` as the recording script writes them), whether it validates, and the
  stable/unstable balance per object and per strategy;
- for ``sim-planner``: the planner's hypotheses per object (range over the four orientations, and
  with the three offsets), and the analytic label (thesis 3.2.1, the recipe's thresholds) against
  the physical outcome twice: on the recorded, physically balanced episodes, and on the first
  ``--unselected`` trials of the recording's seed re-run with physics only (what a balanced
  selection cannot tell: how often an analytically stable grasp fails), next to the thesis' table 3.11.
"""

from __future__ import annotations

import argparse
import json
import re
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np

from graspbench import load
from graspbench.data.validate import validate
from recorders.pybullet_rig.trial import STAGES_IN_ORDER

# Thesis table 3.11 as the thesis text keeps it (the PDF's extraction lost the other rows), and its prose.
THESIS_3_11 = (
    "| object | sim | planned | +3∆ | reached | lifted | transported | rotated | pushed | ... |\n"
    "|---|---|---|---|---|---|---|---|---|---|\n"
    "| Salt | s | 11 | 40 | 5 | 1 | - | 7 | 14 | 28, 14+14 (round) |\n"
    "| Salt | u | 5 | 24 | 5 | 1 | 2 | 6 | 1 | |\n"
    "| Bottle | s | 5-6 | 15-23 | 4 | 2 | 3 | 7 | 14 | 30, 26+4 (spray) |\n"
    "| Bottle | u | 11-16 | 45-65 | 2 | 7 | 8 | 8 | 1 | |\n\n"
    "From the thesis' text: analytically stable grasps that failed on the robot: salt bottle 22.2%, pink "
    "bottle 38.4%, spray bottle 30.0%; green cup: 1 of 21 analytically stable failed and 2 of 8 analytically "
    "unstable held; the white and green cups agreed in general."
)


def recording_times(path: Path | None) -> dict[str, int]:
    if path is None or not path.exists():
        return {}
    found = re.findall(r"^(\S+) rc=0 seconds=(\d+)$", path.read_text(), flags=re.M)
    return {name: int(seconds) for name, seconds in found}


def _balance(eps, column: str) -> dict[str, str]:
    table = eps.groupby(column)["label"].value_counts().unstack(fill_value=0)
    return {str(k): f"{int(row.get('stable', 0))}/{int(row.get('unstable', 0))}" for k, row in table.iterrows()}


def summarise(root: Path, seconds: int | None) -> dict:
    ds = load(root)
    eps = ds.episodes
    source = json.loads((root / "meta" / "graspbench_source.json").read_text()).get("recorded", {})
    return {
        "recipe": source.get("recipe", "?"),
        "episodes": len(ds),
        "trials_run": source.get("trials_run"),
        "seconds": seconds,
        "validates": not validate(root),
        "labels": {k: int(v) for k, v in eps["label"].value_counts().items()},
        "by_object": _balance(eps, "object_id"),
        "by_strategy": _balance(eps, "strategy"),
        "by_cell": _balance(eps.assign(cell=eps["object_id"].astype(str) + " " + eps["strategy"].astype(str)), "cell"),
        "task_positives": _task_positives(eps),
    }


def _task_positives(eps) -> dict[str, int]:
    """Positives per task label (hand-over, pouring, dishwashing) for a recording with task labels."""
    from graspbench.data.schema import TASK_NAMES

    labels = np.stack(eps["task_labels"].to_numpy())
    if (labels < 0).all():
        return {}
    return {name: int((labels[:, i] == 1).sum()) for i, name in enumerate(TASK_NAMES)}


def _range(lo: int, hi: int) -> str:
    return f"{lo}-{hi}" if lo != hi else str(lo)


def _stage_counts(stages) -> str:
    counts = Counter(stages)
    return " / ".join(str(counts.get(s, 0)) for s in STAGES_IN_ORDER)


def planner_table(root: Path, unselected: int) -> dict:
    """Hypothesis counts and analytic-vs-physical agreement for a sim-planner recording."""
    from recorders.pybullet_rig.planner import planned_grasps
    from recorders.pybullet_rig.recipes import get_recipe, object_named
    from recorders.pybullet_rig.recorder import simulate

    ds = load(root)
    source = json.loads((root / "meta" / "graspbench_source.json").read_text())["recorded"]
    recipe = get_recipe(source["recipe"])
    options = recipe.options["planner"]
    rows = {}
    eps = ds.episodes
    analytic = np.array([recipe.settings.thresholds.stable(q) for q in np.stack(eps["quality"].to_numpy())])
    # Unselected: the recording's first trials, physics only (same trials, same outcomes, no sensing).
    fast = replace(recipe.settings, sense=False)
    rerun = [simulate(recipe, int(source["seed"]), i, settings=fast) for i in range(unselected)]
    for name in dict.fromkeys(c[0] for c in recipe.combos):
        _, scale, _ = next(c for c in recipe.combos if c[0] == name)
        obj = object_named(name, scale)
        _, table = planned_grasps(obj, orientations=tuple(options["orientations"]), offsets=(0.0,))
        per_orientation = Counter(o for o, _, _ in table)
        lo, hi = min(per_orientation.values()), max(per_orientation.values())
        offsets = len(options["offsets_m"])
        mine = (eps["object_id"] == obj.object_id).to_numpy()
        physical = (eps["label"] == "stable").to_numpy()
        trials = [r for r in rerun if r.contact and r.meta.object_id == obj.object_id]
        a = np.array([r.analytic_stable for r in trials], bool)
        p = np.array([r.meta.label == "stable" for r in trials], bool)
        rows[name] = {
            "planned": _range(lo, hi),
            "with_offsets": _range(lo * offsets, hi * offsets),
            "recorded": {
                "analytic_s": _stage_counts(eps["stage"][mine & analytic]),
                "analytic_u": _stage_counts(eps["stage"][mine & ~analytic]),
                "agreement": float(np.mean(analytic[mine] == physical[mine])),
            },
            "unselected": {
                "trials": len(trials),
                "analytic_s": int(a.sum()),
                "analytic_u": int((~a).sum()),
                "s_failed": f"{int((a & ~p).sum())}/{int(a.sum())}",
                "u_held": f"{int((~a & p).sum())}/{int((~a).sum())}",
                "agreement": float(np.mean(a == p)) if len(a) else float("nan"),
            },
        }
    return {"recipe": recipe.id, "unselected_trials": unselected, "objects": rows}


def _markdown(recipes: list[dict], planner: dict | None, machine: str) -> str:
    lines = [
        "# The recipes' datasets",
        "",
        "Generated by `python -m recorders.pybullet_rig.recipe_report` from recordings of every shipped recipe "
        f"at its default size, seed 0, `--workers 2` ({machine}). Balance is stable/unstable.",
        "",
        "| recipe | episodes | stable/unstable | trials run | recording | validates |",
        "|---|---|---|---|---|---|",
    ]
    for r in recipes:
        minutes = f"{r['seconds'] / 60:.1f} min" if r["seconds"] else "?"
        lines.append(
            f"| {r['recipe']} | {r['episodes']} | {r['labels'].get('stable', 0)}/{r['labels'].get('unstable', 0)} "
            f"| {r['trials_run']} | {minutes} | {'yes' if r['validates'] else 'NO'} |"
        )
    for r in recipes:
        lines += [
            "",
            f"## {r['recipe']}",
            "",
            "per object: " + ", ".join(f"{k} {v}" for k, v in r["by_object"].items()),
            "",
            "per strategy: " + ", ".join(f"{k} {v}" for k, v in r["by_strategy"].items()),
        ]
        cells = r.get("by_cell", {})
        if cells and len(set(cells.values())) == 1:
            lines += [
                "",
                f"per object x strategy cell: every one of the {len(cells)} cells {next(iter(cells.values()))}",
            ]
        elif cells:
            lines += ["", "per object x strategy cell: " + ", ".join(f"{k} {v}" for k, v in cells.items())]
        if r["task_positives"]:
            lines += [
                "",
                "task positives (of "
                + str(r["episodes"])
                + "): "
                + ", ".join(f"{k} {v}" for k, v in r["task_positives"].items()),
            ]
    if planner:
        lines += [
            "",
            "## sim-planner: analytic against physical, next to the thesis' table 3.11",
            "",
            "Stages are counted as reached / lifted / transported / rotated / pushed (the highest held; "
            "stable = at least rotated). *Recorded* is the balanced dataset (selected by the physical label, "
            "so it cannot say how often analytic stability fails); *unselected* re-runs the recording's first "
            f"{planner['unselected_trials']} trials with physics only.",
            "",
            "| object | planned (per orientation) | +3∆ | recorded: analytic s → stages | analytic u → stages "
            "| agreement | unselected: analytic s failed | analytic u held | agreement |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for name, row in planner["objects"].items():
            rec, un = row["recorded"], row["unselected"]
            lines.append(
                f"| {name} | {row['planned']} | {row['with_offsets']} | {rec['analytic_s']} | {rec['analytic_u']} "
                f"| {rec['agreement']:.0%} | {un['s_failed']} | {un['u_held']} | {un['agreement']:.0%} |"
            )
        failed = [tuple(map(int, row["unselected"]["s_failed"].split("/"))) for row in planner["objects"].values()]
        held = [tuple(map(int, row["unselected"]["u_held"].split("/"))) for row in planner["objects"].values()]
        f, n = map(sum, zip(*failed))
        h, m = map(sum, zip(*held))
        lines += [
            "",
            f"Over all five objects (unselected): {f} of {n} analytically stable grasps failed physically "
            f"({f / max(n, 1):.0%}); {h} of {m} analytically unstable grasps held ({h / max(m, 1):.0%}).",
            "",
            "The thesis' table 3.11 (GraspIt analysis in simulation against the real robot):",
            "",
            THESIS_3_11,
        ]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, required=True, help="folder with one recording per recipe")
    parser.add_argument("--times", type=Path, help="recording times, lines 'NAME rc=0 seconds=S'")
    parser.add_argument("--out", type=Path, default=Path("docs/recipes"))
    parser.add_argument("--unselected", type=int, default=200, help="sim-planner trials to re-run unselected")
    parser.add_argument("--machine", default="2 cores, no GPU")
    parser.add_argument(
        "--merge", action="store_true", help="keep the committed entries of recipes not recorded under --datasets"
    )
    args = parser.parse_args(argv)
    times = recording_times(args.times)
    roots = sorted(p for p in args.datasets.iterdir() if (p / "meta" / "info.json").exists())
    recipes = [summarise(root, times.get(root.name)) for root in roots]
    planner_root = next((root for root, r in zip(roots, recipes) if r["recipe"].startswith("sim-planner")), None)
    planner = planner_table(planner_root, args.unselected) if planner_root else None
    committed = args.out / "recipes.json"
    if args.merge and committed.exists():
        old = json.loads(committed.read_text())
        fresh = {r["recipe"] for r in recipes}
        recipes = sorted(
            [*recipes, *(r for r in old["recipes"] if r["recipe"] not in fresh)], key=lambda r: r["recipe"]
        )
        planner = planner or old.get("planner")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "recipes.json").write_text(json.dumps({"recipes": recipes, "planner": planner}, indent=2) + "\n")
    (args.out / "README.md").write_text(_markdown(recipes, planner, args.machine))
    print(args.out / "README.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
