"""The vectorised scores of many folds (:func:`many_fold_scores`) against scikit-learn's, fold by
fold (:func:`fold_scores`), on random folds built to hit the hard cases: ties within and across
classes, P(stable) on a coarse grid (collinear ROC points that ``drop_intermediate`` drops), one-class
folds, folds of one episode, P exactly 0 or 1, classes that do not follow P, and folds of 20, 40 or
60 unstable grasps, where TPR at FPR <= 5 % is decided at the bound. The shipped records:
test_shipped_records.py."""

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
        # classes that do not always follow P: a label metric read from P would be caught
        preds.append((p > 0.5).astype(int) if rng.random() < 0.5 else rng.integers(0, 2, n))
    return ys, preds, ps


def _folds_at_the_fpr_bound(rng, k):
    """Folds with 20, 40 or 60 unstable grasps on coarse grids: ROC points at FPR exactly 5 % and
    around it, kept and dropped, where TPR at FPR <= 5 % is decided."""
    ys, preds, ps = [], [], []
    for _ in range(k):
        neg, pos = int(rng.choice([20, 40, 60])), int(rng.integers(1, 30))
        y = rng.permutation(np.r_[np.zeros(neg, int), np.ones(pos, int)])
        grid = int(rng.choice([3, 5, 8, 20]))
        p = np.clip(rng.integers(0, grid + 1, len(y)) / grid + 0.25 * (y - 0.5), 0, 1)
        ys.append(y)
        ps.append(p)
        preds.append(rng.integers(0, 2, len(y)))
    return ys, preds, ps


def _assert_same(ys, preds, ps, names=None):
    many = many_fold_scores(ys, preds, ps, names)
    for i, (y, pred, p) in enumerate(zip(ys, preds, ps)):
        want = fold_scores(y, pred, p)
        for m in many:
            a, b = many[m][i], want[m]
            assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= TOL, (m, i, a, b, y.tolist(), p.tolist())


@pytest.mark.parametrize("case", range(4))
def test_every_metric_matches_scikit_learn_fold_by_fold(seed, case):
    rng = np.random.default_rng([seed, case])
    _assert_same(*_random_folds(rng, 300))


def test_tpr_at_fpr05_matches_at_and_around_the_bound(seed):
    _assert_same(*_folds_at_the_fpr_bound(np.random.default_rng([seed, 99]), 300))


def test_an_empty_fold_scores_nan_and_bad_input_is_refused():
    y, p = np.array([1, 0, 1, 0]), np.array([0.9, 0.2, 0.7, 0.1])
    many = many_fold_scores([y, np.zeros(0, int), y], [y, np.zeros(0, int), y], [p, np.zeros(0), p])
    assert all(np.isnan(v[1]) and v[0] == v[2] for v in many.values())
    with pytest.raises(ValueError, match="NaN"):
        many_fold_scores([y], [y], [np.array([0.9, np.nan, 0.7, 0.1])])
    with pytest.raises(ValueError, match="one value per test episode"):
        many_fold_scores([y, y], [y, y], [p[:1], np.r_[p, 0.5, 0.5, 0.5]])
    with pytest.raises(ValueError, match="0 or 1"):
        many_fold_scores([np.array([0, 2])], [np.array([0, 1])], [np.array([0.1, 0.9])])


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
