"""Two-loop grasp adaptation (thesis 5.4.4, figures 5.9-5.10) with the Bayesian network, on rig scenes.

    python -m experiments.adaptation --train TRAIN_DATASET --scenes SCENE_DATASET [--target pouring]
                                   [--per-scene 8] [--out FILE]

A scene is one object instance with a queue of planned grasp hypotheses: ``--per-scene``
consecutive recorded trials of one ``object_id`` in the scene recording, in index order. For each
scene the first loop rejects the hypotheses the partial-observation query P(S | O, A1-A3)
predicts will fail (object and hand pose only, before execution); the first one it accepts is
executed, and the second loop rejects it again if the full-observation query P(S | O, A, H) (after
the fingers close) predicts failure, moving on to the next hypothesis; a grasp both loops accept
is lifted, and its recorded outcome is the scene's result. The baseline executes the planner's
first hypothesis. The rig recorded every hypothesis with its outcome test, so every decision is
made exactly as online and its consequence is looked up, not re-simulated: the numbers are what
the adaptation would have got, but the rejected grasps were executed by the recorder too.

The BN is trained on another recording (``--train``), its number of states chosen by 5-fold
cross-validated AUC on that recording alone. ``--target`` is the commanded task (``hand_over``,
``pouring``, ``dishwashing``: the BN predicts that task's label and a scene succeeds when the
lifted grasp is good for the task; both recordings need task labels, e.g. ``sim-tasks``), or
``label`` (stability, the default).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

PARTIAL_MODALITIES = ("object", "pose")


def targets(dataset, target: str = "label") -> np.ndarray:
    """Stability (``label``) or a task label (1 good, 0 bad) of every episode; -1 where unknown."""
    from graspbench.harness.tasks import task_label

    return dataset.labels if target == "label" else task_label(dataset, target)


def fit_bn(train, y, seed: int = 0):
    """A BN on every episode of ``train`` with targets ``y``, ``n_states`` picked by 5-fold AUC within it."""
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import StratifiedKFold

    from baselines.bayesnet import BayesNetStability

    folds = list(StratifiedKFold(5, shuffle=True, random_state=seed).split(np.zeros(len(y)), y))
    scores = {}
    for n_states in BayesNetStability.param_grid["n_states"]:
        aucs = [
            roc_auc_score(
                y[te], BayesNetStability(n_states=n_states).fit(train[tr], y[tr]).predict_proba(train[te])[:, 1]
            )
            for tr, te in folds
        ]
        scores[n_states] = float(np.mean(aucs))
    best = max(scores, key=scores.get)  # first on ties, as GridSearchCV
    return BayesNetStability(n_states=best).fit(train, y), scores


def scenes(dataset, per_scene: int) -> list[np.ndarray]:
    """Positions of each scene's hypotheses: ``per_scene`` consecutive trials of one object instance."""
    ids = np.asarray(dataset.episode_field("object_id")).astype(str)
    out = []
    for object_id in sorted(set(ids)):
        where = np.flatnonzero(ids == object_id)
        out += [where[i : i + per_scene] for i in range(0, len(where) - per_scene + 1, per_scene)]
    return out


def adapt(p_partial: np.ndarray, p_full: np.ndarray, threshold: float = 0.5) -> dict:
    """The two loops over one scene's hypotheses (in order): which one is lifted, and what was rejected."""
    rejected_partial = rejected_full = 0
    for i, (before, after) in enumerate(zip(p_partial, p_full)):
        if before < threshold:
            rejected_partial += 1
        elif after < threshold:
            rejected_full += 1
        else:
            return {"lifted": i, "rejected_partial": rejected_partial, "rejected_full": rejected_full}
    return {"lifted": None, "rejected_partial": rejected_partial, "rejected_full": rejected_full}


def run(train, scene_data, per_scene: int = 8, threshold: float = 0.5, target: str = "label") -> dict:
    y_train = targets(train, target)
    known = np.flatnonzero(y_train >= 0)
    if len(np.unique(y_train[known])) < 2:
        raise SystemExit(f"--train: the {target} label takes fewer than two values there (recorded with task labels?)")
    model, grid = fit_bn(train[known], y_train[known])
    y = targets(scene_data, target)
    if (y < 0).any():
        raise SystemExit(f"--scenes: {int((y < 0).sum())} episodes have no {target} label")
    p_full = model.predict_proba(scene_data)[:, 1]
    p_partial = model.predict_proba_partial(scene_data.restrict(PARTIAL_MODALITIES))[:, 1]
    results = []
    for where in scenes(scene_data, per_scene):
        r = adapt(p_partial[where], p_full[where], threshold)
        r["object_id"] = str(np.asarray(scene_data.episode_field("object_id"))[where[0]])
        r["success"] = None if r["lifted"] is None else bool(y[where[r["lifted"]]])
        r["first_success"] = bool(y[where[0]])
        results.append(r)
    lifted = [r for r in results if r["lifted"] is not None]
    summary = {
        "target": target,
        "scenes": len(results),
        "per_scene": per_scene,
        "threshold": threshold,
        "bn_n_states": model.n_states,
        "bn_cv_auc": grid,
        "hypotheses_success_rate": float(y.mean()),
        "first_hypothesis_success_rate": float(np.mean([r["first_success"] for r in results])) if results else None,
        "adapted_success_rate": float(np.mean([r["success"] for r in lifted])) if lifted else None,
        "scenes_with_no_accepted_grasp": len(results) - len(lifted),
        "mean_rejected_partial": float(np.mean([r["rejected_partial"] for r in results])) if results else None,
        "mean_rejected_full": float(np.mean([r["rejected_full"] for r in results])) if results else None,
    }
    by_object = {}
    for r in results:
        by_object.setdefault(r["object_id"].split("@")[0], []).append(r)
    summary["by_object"] = {
        name: {
            "scenes": len(rs),
            "first": float(np.mean([r["first_success"] for r in rs])),
            "adapted": float(np.mean([r["success"] for r in rs if r["success"] is not None]))
            if any(r["success"] is not None for r in rs)
            else None,
            "rejected_partial": float(np.mean([r["rejected_partial"] for r in rs])),
            "rejected_full": float(np.mean([r["rejected_full"] for r in rs])),
        }
        for name, rs in sorted(by_object.items())
    }
    return {"summary": summary, "scenes": results}


def main(argv=None) -> int:
    import graspbench

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", required=True, help="dataset the BN is trained on")
    parser.add_argument("--scenes", required=True, help="another recording: its trials are the scenes' hypotheses")
    parser.add_argument("--per-scene", type=int, default=8)
    parser.add_argument("--threshold", type=float, default=0.5)
    parser.add_argument("--target", default="label", help="label (stability), hand_over, pouring or dishwashing")
    parser.add_argument("--out", help="write the per-scene results as JSON")
    args = parser.parse_args(argv)
    result = run(graspbench.load(args.train), graspbench.load(args.scenes), args.per_scene, args.threshold, args.target)
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    print(json.dumps(result["summary"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
