"""The vectorised scores of many folds (:func:`many_fold_scores`) against scikit-learn's, fold by
fold (:func:`fold_scores`), on random folds built to hit the hard cases: ties within and across
classes, P(stable) on a coarse grid (collinear ROC points that ``drop_intermediate`` drops), one-class
folds, folds of one episode, and P exactly 0 or 1. The shipped records: test_shipped_records.py."""

from __future__ import annotations

import numpy as np
import pytest

from graspbench.harness.metrics import METRICS, fold_scores, many_fold_scores

pytestmark = pytest.mark.both  # scikit-learn's metrics, the reference, differ between the environments

TOL = 1e-12


def _random_folds(rng, k):
    ys, preds, ps = [], [], []
    for _ in range(k):
        n = int(rng.choice([1, 2, 3, 5, 8, 20, 57]))
        kind = rng.integers(4)
        y = rng.integers(0, 2, n) if kind else np.full(n, rng.integers(0, 2))  # a quarter one-class
        grid = [None, 2, 4, 10, 40][rng.integers(5)]  # coarse grids tie values
        p = rng.random(n) if grid is None else rng.integers(0, grid + 1, n) / grid
        if rng.random() < 0.3:
            p = np.clip(p + 0.3 * (y - 0.5), 0, 1)  # informative
        ys.append(y)
        ps.append(p)
        preds.append((p > 0.5).astype(int))
    return ys, preds, ps


def _assert_same(ys, preds, ps, names=None):
    many = many_fold_scores(ys, preds, ps, names)
    for i, (y, pred, p) in enumerate(zip(ys, preds, ps)):
        want = fold_scores(y, pred, p)
        for m in many:
            a, b = many[m][i], want[m]
            assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= TOL, (m, i, a, b, y.tolist(), p.tolist())


@pytest.mark.parametrize("case", range(6))
def test_every_metric_matches_scikit_learn_fold_by_fold(seed, case):
    rng = np.random.default_rng([seed, case])
    _assert_same(*_random_folds(rng, 300))


def test_collinear_roc_points_are_dropped_as_scikit_learn_drops_them():
    # thresholds 0.9, 0.8, 0.7, each with one stable and one unstable grasp of 3 stable, 40 unstable:
    # the middle ROC point (FPR 2/40 = 5 %, TPR 2/3) lies on a line and roc_curve drops it, so the
    # best threshold with FPR <= 5 % it offers is the first (TPR 1/3)
    y = np.r_[1, 0, 1, 0, 1, 0, np.zeros(37, int)]
    p = np.r_[0.9, 0.9, 0.8, 0.8, 0.7, 0.7, np.full(37, 0.1)]
    many = many_fold_scores([y], [(p > 0.5).astype(int)], [p], ["tpr_at_fpr05"])["tpr_at_fpr05"][0]
    assert many == fold_scores(y, (p > 0.5).astype(int), p)["tpr_at_fpr05"]
    assert many == pytest.approx(1 / 3)  # with the collinear point kept it would read 2/3


def test_a_subset_of_metrics_and_no_folds():
    rng = np.random.default_rng(3)
    ys, preds, ps = _random_folds(rng, 20)
    assert list(many_fold_scores(ys, preds, ps, ["roc_auc", "accuracy"])) == ["roc_auc", "accuracy"]
    _assert_same(ys, preds, ps, ["roc_auc", "accuracy"])
    assert all(len(v) == 0 for v in many_fold_scores([], [], []).values())
    assert set(many_fold_scores(ys, preds, ps)) == set(METRICS)
