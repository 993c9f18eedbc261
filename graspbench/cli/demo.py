"""``graspbench demo``: the core end to end, until the PyBullet rig lands.

Writes a synthetic dataset through lerobot, validates it, summarises it, runs the predictor
contract on a predictor and scores it by stratified 5-fold cross-validation with scikit-learn.
The data is synthetic (see :mod:`graspbench.synthetic`), so the score says the plumbing works,
not how well anything predicts grasp stability.
"""

from __future__ import annotations

from pathlib import Path

NAME = "demo"
HELP = "write a small synthetic dataset with lerobot, validate it, check and cross-validate a predictor"


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="demo-output/synthetic", help="dataset folder (reused if already valid)")
    parser.add_argument("--episodes", type=int, default=120, help="episodes to write (default 120)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--predictor", required=True, help="entry-point name or path/to/file.py:Class")


def run(args) -> int:
    import numpy as np
    from sklearn.model_selection import StratifiedKFold, cross_val_score

    from graspbench.check import check_predictor
    from graspbench.cli.info import run as info_run
    from graspbench.dataset import load
    from graspbench.errors import DatasetError
    from graspbench.registry import resolve_predictor
    from graspbench.synthetic import write_synthetic_dataset
    from graspbench.validate import validate

    if args.episodes < 30:
        raise DatasetError(f"--episodes {args.episodes}: the demo's 5-fold cross-validation needs at least 30")
    cls = resolve_predictor(args.predictor)  # fail before writing anything
    out = Path(args.out)
    if out.exists():
        problems = validate(out)
        if problems:
            raise DatasetError(f"{out}: exists and is not a valid dataset ({problems[0]}); pass another --out")
        print(f"[1/4] reusing the dataset at {out}")
        ds = load(out)
    else:
        print(f"[1/4] writing {args.episodes} synthetic episodes with lerobot to {out}")
        out.parent.mkdir(parents=True, exist_ok=True)
        ds = write_synthetic_dataset(out, n_episodes=args.episodes, seed=args.seed, progress=True)
        problems = validate(out)
        if problems:
            raise DatasetError(f"{out}: freshly written dataset fails validation: {problems[0]}")
    print(f"[2/4] validated {out}: no problems")
    info_run(type("Args", (), {"path": str(out), "json": False})())
    print(f"[3/4] check_predictor({cls.__name__})")
    report = check_predictor(cls(), ds, raise_on_failure=False)
    print(report)
    if not report.ok:
        return 1
    y = ds.labels
    if np.bincount(y, minlength=2).min() < 5:
        raise DatasetError(f"{out}: fewer than 5 episodes of one class; 5-fold cross-validation needs more")
    cv = StratifiedKFold(n_splits=5, shuffle=True, random_state=args.seed)
    scores = cross_val_score(cls(), ds.restrict(cls.card.modalities), y, cv=cv, scoring="accuracy")
    print(f"[4/4] {cls.card.name}: 5-fold accuracy {scores.mean():.3f} +- {scores.std():.3f} "
          f"(folds {', '.join(f'{s:.3f}' for s in scores)}; majority class {max(y.mean(), 1 - y.mean()):.3f})")
    print("      synthetic data: this shows the pipeline runs, not how well anything predicts stability")
    return 0 if np.isfinite(scores).all() else 1
