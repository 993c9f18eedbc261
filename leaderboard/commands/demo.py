"""``graspbench demo``: the package end to end on the embedded default, the PyBullet rig.

Records a small balanced dataset with a rig (``--rig pybullet --recipe sim-hierarchy-v3``), validates
it, summarises it, runs the predictor contract on ``--predictor``, then scores it and every
installed predictor (the baselines), each submitted through ``graspbench submit`` (sandboxed; signed
records in ``<out>-leaderboard``), with the harness's repeated double cross-validation
(``--repeats`` x 5 outer x 3 inner folds, each predictor's grid searched in the inner loop) on
splits stored once for all of them; then a comparison table with corrected resampled t-tests, the
figures, and the leaderboard page built from the records (``<out>-results/site/index.html``).
With ``--rig synthetic`` it writes synthetic episodes instead (no physics; see
:mod:`graspbench.data.synthetic`), which shows the plumbing only.
"""

from __future__ import annotations

import time
from pathlib import Path

NAME = "demo"
HELP = (
    "record a small dataset (PyBullet rig by default), validate it, check a predictor, submit it and the "
    "baselines, and build the leaderboard page"
)


def add_arguments(parser) -> None:
    parser.add_argument("--predictor", required=True, help="entry-point name or path/to/file.py:Class")
    parser.add_argument("--rig", default="pybullet", help="registered rig, or 'synthetic' (default pybullet)")
    parser.add_argument("--recipe", default="sim-hierarchy-v3", help="the rig's recipe (default sim-hierarchy-v3)")
    parser.add_argument("--out", type=Path, help="dataset folder (reused if already valid; default demo-output/RIG)")
    parser.add_argument("--episodes", type=int, default=60, help="episodes to keep (default 60)")
    parser.add_argument("--workers", type=int, default=2, help="parallel simulation workers (default 2)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=2, help="repeats of the double cross-validation (default 2)")
    parser.add_argument("--jobs", type=int, default=2, help="parallel folds (default 2)")
    parser.add_argument(
        "--baselines",
        metavar="NAMES",
        help="comma-separated shipped baselines and floors to score beside --predictor (default: all of them)",
    )
    parser.add_argument(
        "--no-baselines",
        dest="baselines",
        action="store_const",
        const="",
        help="score only --predictor, not the installed predictors too",
    )


class _Steps:
    """Wall-clock seconds of each step of the demo, for its last line."""

    def __init__(self):
        self.start = self.last = time.perf_counter()
        self.times: dict[str, float] = {}

    def done(self, step: str) -> None:
        now = time.perf_counter()
        self.times[step], self.last = now - self.last, now

    def __str__(self) -> str:
        steps = ", ".join(f"{name} {t:.1f} s" for name, t in self.times.items())
        return f"{steps}; {time.perf_counter() - self.start:.1f} s in all"


def _make(args, out: Path):
    from graspbench import load
    from graspbench.rigs import record_once

    out.parent.mkdir(parents=True, exist_ok=True)
    if args.rig == "synthetic":
        print(f"[1/4] writing {args.episodes} synthetic episodes with lerobot to {out}")
        return load(record_once("synthetic", out, episodes=args.episodes, seed=args.seed))
    print(f"[1/4] recording {args.episodes} balanced episodes with the {args.rig} rig ({args.recipe}) to {out}")
    return load(
        record_once(
            args.rig,
            out,
            episodes=args.episodes,
            seed=args.seed,
            recipe=args.recipe,
            balanced=True,
            workers=args.workers,
        )
    )


def run(args) -> int:
    import numpy as np

    from graspbench import load
    from graspbench.cli.info import run as info_run
    from graspbench.data.validate import validate
    from graspbench.errors import DatasetError, RegistryError
    from graspbench.predictors.checks import check_predictor
    from graspbench.predictors.registry import resolve_predictor
    from leaderboard.refresh import shipped_predictors

    if args.episodes < 30:
        raise DatasetError(f"--episodes {args.episodes}: the demo's 5 x 3-fold cross-validation needs at least 30")
    cls = resolve_predictor(args.predictor)  # fail before recording anything
    # The baselines and the floors every score is read against (the single-modality probes are for
    # `python -m experiments.task_measures`).
    shipped = shipped_predictors()
    if args.baselines is not None:
        wanted = [n for n in args.baselines.split(",") if n]
        unknown = [n for n in wanted if n not in shipped]
        if unknown:
            from graspbench.utils.names import did_you_mean

            hints = {n: did_you_mean(n, shipped).removeprefix("; ") for n in unknown}
            named = ", ".join(n + (f" ({hints[n]})" if hints[n] else "") for n in unknown)
            raise RegistryError(f"--baselines: {named} not among the shipped {', '.join(shipped)}")
        shipped = wanted
    out = args.out or Path("demo-output") / args.rig
    clock = _Steps()
    if out.exists():
        problems = validate(out)
        if problems:
            raise DatasetError(f"{out}: exists and is not a valid dataset ({problems[0]}); pass another --out")
        print(f"[1/4] reusing the dataset at {out}")
        ds = load(out)
    else:
        ds = _make(args, out)
        clock.done("record")
        problems = validate(out)
        if problems:
            raise DatasetError(f"{out}: freshly written dataset fails validation: {problems[0]}")
    if "record" not in clock.times:
        clock.done("record")  # reused: the time it took to validate and open it
    print(f"[2/4] validated {out}: no problems")
    info_run(type("Args", (), {"path": str(out), "json": False})())
    clock.done("validate")
    print(f"[3/4] check_predictor({cls.__name__})")
    report = check_predictor(cls(), ds, raise_on_failure=False)
    print(report)
    clock.done("check")
    if not report.ok:
        return 1
    y = ds.labels
    if np.bincount(y, minlength=2).min() < 8:
        raise DatasetError(f"{out}: fewer than 8 episodes of one class; 5 x 3-fold cross-validation needs more")
    from graspbench.harness.plots import plot_records
    from graspbench.harness.results import compare_table, load, main_score
    from graspbench.harness.tasks import Task
    from leaderboard.site import build_site, records_in
    from leaderboard.submit import submit

    task = Task(
        f"demo-{out.name}",
        1,
        out.name,
        protocol={"kind": "rdcv", "repeats": args.repeats, "outer": 5, "inner": 3},
        main_score="balanced_accuracy",
        scores=("roc_auc", "tpr_at_fpr05"),
        seed=args.seed,
        description="the demo: repeated double cross-validation on the demo recording",
    )
    results = out.parent / f"{out.name}-results"
    board = out.parent / f"{out.name}-leaderboard"
    print(
        f"[4/4] {task.id}: {args.repeats} x 5 outer x 3 inner folds on {len(ds)} episodes "
        f"(majority class {max(y.mean(), 1 - y.mean()):.3f}); each predictor submitted to {board} (sandboxed)"
    )
    rows = [(cls.card.name, args.predictor)] + [(name, name) for name in shipped]
    records = []
    for name, spec in rows:
        (path,) = submit(
            spec, [task], data=out, leaderboard=board, jobs=args.jobs, split_store=results / "splits", progress=True
        )
        record = load(path)
        s = main_score(record)
        grid = f", grid of {len(record['predictor']['grid'])}" if len(record["predictor"]["grid"]) > 1 else ""
        print(
            f"      {name:24s} balanced accuracy {s['mean']:.3f} +- {s['std']:.3f} over {s['n']} repeats "
            f"({record['run']['wall_s']:.0f} s{grid}, {len(record['failed'])} failed folds)"
        )
        records.append(record)
    clock.done("score")
    print(compare_table(records))
    figures = plot_records(records, results / "figures")
    print(f"      figures: {', '.join(str(f) for f in figures)}")
    index = build_site(records_in(board / "records"), results / "site")
    print(f"      leaderboard: open {index.resolve().as_uri()}")
    clock.done("figures and page")
    print(f"      step times: {clock}")
    if args.rig == "synthetic":
        print("      synthetic data: this shows the pipeline runs, not how well anything predicts stability")
    return 0 if all(r["summary"] for r in records) else 1
