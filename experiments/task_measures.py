"""What each task measures: every floor, each single modality and each baseline, on the same splits.

    python -m experiments.task_measures [--track hierarchy] [--repeats 10] [--data DIR]
        [--predictors ...] [--jobs 2] [--out docs/tasks]

For every current (not deprecated) task of the tracks asked for, every predictor the task lets
read what it reads is scored through the harness on the task's stored splits, the first
``--repeats`` repeats for all of them, so every comparison is paired fold by fold. Then, per task:

- the **floors**: the majority class, the strongest model on the final joint angles, the
  object-and-grasp prior and (where the task shows pose) the best pose-only model: none reads touch;
- **touch only**, **joints only** (the joints floor), **touch + joints** with one learner family;
- each **baseline**;
- whether touch carries signal beyond the floor: the claim "touch only > the best floor" tested
  one-sided at 95 % on the paired per-fold main scores with Nadeau and Bengio's corrected variance
  (:func:`graspbench.harness.statistics.greater`): held, not held or inconclusive;
- the lift of the best baseline over the best floor, and the best baseline's ROC AUC.

It writes ``<out>/README.md`` (the page) and ``<out>/measures.json`` (the numbers it is built
from), and updates ``graspbench/harness/tracks/references.json`` (per task: the best floor, the
best baseline and the lift, which ``graspbench tasks TASK`` prints); the records stay in
``<out>/records`` (reused when rerun).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from graspbench.harness.evaluate import evaluate, refuse_hidden
from graspbench.harness.results import load as load_record
from graspbench.harness.results import main_score, unit_values
from graspbench.harness.statistics import HELD, Estimate, greater
from graspbench.harness.tasks import REFERENCES, all_tasks, resolve_data, tracks
from graspbench.predictors.registry import make_predictor

FLOORS = ("floor-majority", "floor-joints", "floor-object-grasp", "probe-pose")
PROBES = ("probe-touch", "floor-joints", "probe-touch-joints")  # touch only, joints only, touch + joints
BASELINES = ("adaboost", "svm", "klr", "bn")
_PARAMS = {"klr": {"variant": "tactile"}}  # KLR reads touch alone where the task hides pose


def _fits(name: str, task) -> bool:
    try:
        refuse_hidden(make_predictor(name, **_params(name, task)), task)
    except Exception:  # noqa: BLE001 - it reads what the task hides: not measured here
        return False
    return True


def _params(name: str, task) -> dict:
    if name == "klr" and "pose" in task.modalities:
        return {}
    return _PARAMS.get(name, {})


def measure(task, dataset, names, *, repeats: int, out: Path, jobs: int, progress: bool) -> dict:
    """Every predictor of ``names`` that fits ``task``, scored on its first ``repeats`` repeats."""
    records = {}
    for name in names:
        if not _fits(name, task):
            continue
        path = out / "records" / f"{task.name}-v{task.version}" / f"{name}.json"
        if path.exists():
            records[name] = load_record(path)
            continue
        repeat = repeats if task.protocol.repeats_total is not None else None
        start = time.perf_counter()
        records[name] = evaluate(
            make_predictor(name, **_params(name, task)),
            task,
            dataset,
            out=path,
            repeats=repeat,
            jobs=jobs,
            progress=progress,
        )
        if progress:
            print(f"  {task.id} {name}: {main_score(records[name])['mean']:.3f} ({time.perf_counter() - start:.0f} s)")
    return records


def _estimate(record: dict, metric: str) -> Estimate:
    return Estimate.of(unit_values(record, metric), test_fraction=record["splits"]["test_fraction"])


def summarise(task, records: dict) -> dict:
    """The page's numbers for one task (see the module docstring)."""
    metric = task.main_score
    est = {n: _estimate(r, metric) for n, r in records.items()}
    auc = {n: _estimate(r, "roc_auc") for n, r in records.items()}
    floors = [n for n in FLOORS if n in est]
    best_floor = max(floors, key=lambda n: est[n].mean)
    baselines = [n for n in BASELINES if n in est]
    best = max(baselines, key=lambda n: est[n].mean) if baselines else None
    out = {
        "task": task.id,
        "track": task.track,
        "main_score": metric,
        "episodes": records[best_floor]["dataset"]["episodes"],
        "repeats": records[best_floor]["splits"]["repeats"],
        "scores": {n: {"mean": e.mean, "interval": list(e.interval()), "auc": auc[n].mean} for n, e in est.items()},
        "best_floor": best_floor,
        "best_baseline": best,
        "harness_s": float(sum(r["run"]["wall_s"] for r in records.values())),
    }
    if "probe-touch" in records:
        tf = records[best_floor]["splits"]["test_fraction"]
        claim = greater(
            unit_values(records["probe-touch"], metric),
            unit_values(records[best_floor], metric),
            test_fraction=tf,
            claim=f"touch only > {best_floor}",
        )
        out["touch_beyond_floor"] = {"verdict": claim.verdict, "diff": claim.diff, "low": claim.low, "high": claim.high}
    if "probe-touch" in est and "floor-joints" in est:
        out["touch_minus_joints"] = est["probe-touch"].mean - est["floor-joints"].mean
    if best is not None:
        out["lift"] = est[best].mean - est[best_floor].mean
        out["best_baseline_auc"] = auc[best].mean
    return out


def page(rows: list[dict], repeats: int, took_s: float) -> str:
    names = [
        n for n in (*FLOORS, "probe-touch", "probe-touch-joints", *BASELINES) if any(n in r["scores"] for r in rows)
    ]
    head = ["task", "episodes", *names, "touch > best floor", "lift of the best baseline"]
    lines = [
        "# What each task measures",
        "",
        f"`python -m experiments.task_measures --track hierarchy --repeats {repeats} --out docs/tasks` "
        f"(the records took {took_s / 60:.0f} min of harness time on 2 cores). Every predictor on the task's "
        f"stored splits, the first {repeats} "
        "repeats for all (paired fold by fold); each cell is the main score's mean and its 95 % t-interval with "
        "Nadeau and Bengio's corrected variance. Floors (no touch): majority class, the joints floor (the best of "
        "logistic regression, an RBF SVM and a random forest on the final joint angles), the object-and-grasp prior, "
        "the pose probe; probes: touch only and touch + joints with the same learners; then the baselines. "
        '"touch > best floor": the one-sided 95 % test of touch only against the best floor on paired folds.',
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for r in rows:
        cells = []
        for n in names:
            s = r["scores"].get(n)
            if s is None:
                cells.append("–")
                continue
            lo, hi = np.clip(s["interval"], 0, 1)
            mark = "**" if n in (r["best_floor"], r["best_baseline"]) else ""
            cells.append(f"{mark}{s['mean']:.3f}{mark} [{lo:.2f}, {hi:.2f}]")
        t = r.get("touch_beyond_floor")
        verdict = f"{t['verdict']} (Δ {t['diff']:+.3f}, ≥ {t['low']:+.3f})" if t else "–"
        lift = f"{r['lift']:+.3f} ({r['best_baseline']} over {r['best_floor']})" if "lift" in r else "–"
        name = r["task"].removeprefix("graspbench/")
        lines.append(
            f"| {name} ({r['main_score']}) | {r['episodes']} | " + " | ".join(cells) + f" | {verdict} | {lift} |"
        )
    levels = _levels(rows)
    if levels:
        lines += [
            "",
            "## The information hierarchy against its goals",
            "",
            "Means over the nodes of each level (issue 21's goals: the best floor at most 0.65, touch only ahead "
            "of joints only by at least 0.05, the best baseline's lift over the best floor at least 0.10, no "
            "node's best baseline above ROC AUC 0.97).",
            "",
            "| level | nodes | best floor | touch − joints | lift of the best baseline "
            "| highest AUC of a best baseline |",
            "|---|---|---|---|---|---|",
        ]
        for level, s in levels.items():
            lines.append(
                f"| {level} | {s['nodes']} | {s['floor']:.3f} | {s['touch_minus_joints']:+.3f} | "
                f"{s['lift']:+.3f} | {s['max_auc']:.3f} |"
            )
    return "\n".join(lines) + "\n"


def _levels(rows: list[dict]) -> dict[str, dict]:
    out = {}
    for level in ("L1", "L2", "L3"):
        mine = [r for r in rows if r["task"].startswith(f"graspbench/sim-hierarchy-{level}")]
        if not mine:
            continue
        out[level] = {
            "nodes": len(mine),
            "floor": float(np.mean([r["scores"][r["best_floor"]]["mean"] for r in mine])),
            "touch_minus_joints": float(np.mean([r.get("touch_minus_joints", np.nan) for r in mine])),
            "lift": float(np.mean([r.get("lift", np.nan) for r in mine])),
            "max_auc": float(max(r.get("best_baseline_auc", np.nan) for r in mine)),
        }
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m experiments.task_measures", description=__doc__.split("\n\n")[0])
    parser.add_argument("--track", action="append", help="track id (repeatable; default: every track)")
    parser.add_argument("--task", action="append", help="only these task ids (repeatable)")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument(
        "--data", help="folder holding each task's dataset by name (default: $GRASPBENCH_DATA, the cache)"
    )
    parser.add_argument("--predictors", help="comma-separated predictors (default: the floors, probes and baselines)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("docs/tasks"))
    parser.add_argument(
        "--references",
        type=Path,
        default=REFERENCES,
        help="where the per-task floor and lift go (default: the package's, which `graspbench tasks` reads)",
    )
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    names = args.predictors.split(",") if args.predictors else list(dict.fromkeys((*FLOORS, *PROBES, *BASELINES)))
    chosen = [
        t
        for t in all_tasks().values()
        if not t.deprecated
        and t.target == "label"
        and (not args.track or t.track in args.track)
        and (not args.task or t.id in args.task or t.name in args.task)
    ]
    order = list(tracks())
    chosen.sort(key=lambda t: (order.index(t.track) if t.track in order else 99, t.name))
    rows = []
    for task in chosen:
        data = Path(args.data) / task.dataset if args.data else None
        dataset = resolve_data(task, data)
        records = measure(
            task, dataset, names, repeats=args.repeats, out=args.out, jobs=args.jobs, progress=not args.quiet
        )
        rows.append(summarise(task, records))
    took = sum(r["harness_s"] for r in rows)  # the records' own run times: a rerun that reuses them is not the cost
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "measures.json").write_text(
        json.dumps({"repeats": args.repeats, "wall_s": took, "tasks": rows}, indent=1) + "\n"
    )
    references = {
        r["task"]: {k: r.get(k) for k in ("main_score", "best_floor", "best_baseline", "lift")}
        | {
            "floor": r["scores"][r["best_floor"]]["mean"],
            "baseline": r["scores"][r["best_baseline"]]["mean"] if r["best_baseline"] else None,
            "touch_beyond_floor": (r.get("touch_beyond_floor") or {}).get("verdict"),
        }
        for r in rows
    }
    known = json.loads(args.references.read_text()) if args.references.is_file() else {}
    args.references.write_text(json.dumps({**known, **references}, indent=1, sort_keys=True) + "\n")
    (args.out / "README.md").write_text(page(rows, args.repeats, took))
    held = sum((r.get("touch_beyond_floor") or {}).get("verdict") == HELD for r in rows)
    print(f"wrote {args.out / 'README.md'}: {len(rows)} tasks, touch beyond the floor held in {held}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
