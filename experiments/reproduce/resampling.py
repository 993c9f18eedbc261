"""A grasp bootstrap of the difference of two models' standardised partial AUCs (figure 4.12).

Repeats of cross-validation re-use the same grasps: their pooled out-of-fold pAUCs differ only by how
the folds fell, so the spread of the per-repeat differences (even with Nadeau & Bengio's correction)
misses what varies most with 40 grasps, which grasps were drawn. :func:`bootstrap_pauc_difference`
resamples the grasps instead: stratified by class (every replicate keeps the object's numbers of stable
and unstable grasps, so a pAUC is always defined), the same resample for every repeat and both models
(the comparison stays paired), and the statistic is the mean over repeats of pAUC(A) - pAUC(B). Its
standard error is the replicates' standard deviation.

What it does not cover: the models' out-of-fold scores are taken as fixed. A model retrained on another
draw of grasps would score the same grasp differently; that variation is not in the bootstrap (the folds'
reshuffling enters only as the average over the repeats that were run). It is a standard error of these
scores' ranking on a new sample of grasps, not of the training procedure. And at 20 + 20 grasps it runs
a little small: a nominal one-sided 95 % bound covered the truth 93 % of the time in the binormal world
of fixed models of ``tests/experiments/test_resampling.py`` (an upper bound for a world where retraining
varies the scores more).

:func:`partial_auc_counts` is the work: a resample changes only the grasps' weights, never the
thresholds (the original sample's distinct scores), so all replicates share one sort and are
cumulative weighted sums, equal to scikit-learn's ``roc_auc_score(..., max_fpr=...)`` on the repeated
sample.

Examples
--------
>>> from sklearn.metrics import roc_auc_score
>>> y, s = np.array([0, 0, 0, 0, 0, 1, 1, 1, 1, 1]), np.array([0.1, 0.2, 0.3, 0.4, 0.8, 0.5, 0.6, 0.7, 0.8, 0.9])
>>> round(float(partial_auc(y, s)), 4), round(float(roc_auc_score(y, s, max_fpr=0.2)), 4)
(0.6111, 0.6111)
"""

from __future__ import annotations

import numpy as np
from scipy import stats

MAX_FPR = 0.2


def partial_auc_counts(y, scores, counts, max_fpr: float = MAX_FPR) -> np.ndarray:
    """McClish's standardised partial AUC up to ``max_fpr`` of each row of ``counts`` (multiplicities of
    the grasps), as scikit-learn computes it on ``np.repeat(y, c)``, ``np.repeat(scores, c)``: tied
    scores are one threshold (a diagonal segment), the segment across ``max_fpr`` is interpolated.
    NaN for a row without positives or without negatives.

    In counts, segment k of the ROC runs from (FP, TP) = (F_k - dF_k, T_k - dT_k) to (F_k, T_k); its part
    left of the budget ``max_fpr`` x negatives is dFc_k wide, a trapezoid of heights T_k - dT_k and
    T_k - dT_k + dT_k dFc_k / dF_k (the interpolation, where the segment crosses the budget)."""
    if not 0 < max_fpr <= 1:
        raise ValueError(f"max_fpr must be in (0, 1], got {max_fpr!r}")
    y, scores = np.asarray(y).astype(bool), np.asarray(scores, float)
    counts = np.atleast_2d(np.asarray(counts, float))
    if scores.shape != y.shape or counts.shape[1:] != y.shape:
        raise ValueError(f"y {y.shape}, scores {scores.shape} and counts {counts.shape} do not match")
    order = np.argsort(-scores, kind="stable")
    s, w, pos = scores[order], counts[:, order], y[order]
    starts = np.flatnonzero(np.r_[True, s[1:] != s[:-1]])
    dt = np.add.reduceat(w * pos, starts, axis=1)
    df = np.add.reduceat(w * ~pos, starts, axis=1)
    tps, fps = np.cumsum(dt, axis=1), np.cumsum(df, axis=1)
    p, n = tps[:, -1], fps[:, -1]
    budget = max_fpr * n[:, None]
    dfc = np.minimum(fps, budget) - np.minimum(fps - df, budget)
    with np.errstate(invalid="ignore", divide="ignore"):
        area = np.sum(dfc * (tps - dt + dfc * dt / (2 * np.where(df > 0, df, 1))), axis=1) / (p * n)
    low, high = max_fpr**2 / 2, max_fpr
    out = 0.5 * (1 + (area - low) / (high - low))
    out[(p <= 0) | (n <= 0)] = np.nan
    return out


def partial_auc(y, scores, max_fpr: float = MAX_FPR) -> float:
    """:func:`partial_auc_counts` of the sample itself (every grasp once)."""
    return float(partial_auc_counts(y, scores, np.ones((1, len(np.asarray(y)))), max_fpr)[0])


def _counts(index: np.ndarray, n: int) -> np.ndarray:
    """Rows of grasp indices -> rows of multiplicities (B, n)."""
    index = np.atleast_2d(index)
    flat = (index + n * np.arange(len(index))[:, None]).ravel()
    return np.bincount(flat, minlength=n * len(index)).reshape(len(index), n)


def bootstrap_pauc_difference(y, a, b, *, max_fpr: float = MAX_FPR, n_boot: int = 2000, seed: int = 0) -> dict:
    """Mean over repeats of pAUC(A) - pAUC(B), with its stratified grasp-bootstrap standard error.

    ``a``, ``b``: (R, n) pooled out-of-fold scores of the two models per repeat, column i = grasp i
    (labels ``y``). Returns ``diff`` (on the sample), ``se`` (replicates' standard deviation, ddof 1),
    ``replicates`` (n_boot,) and ``n``. Each class needs two grasps or more.

    :func:`scipy.stats.bootstrap` does the resampling: the two samples are the positive and the
    negative grasps' indices, which it resamples independently (``paired=False``), so each replicate
    keeps the class counts; the vectorised statistic turns the indices into multiplicities and scores
    every repeat and both models on them, so one resample serves all (the pairing is kept).
    """
    y = np.asarray(y).astype(int)
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    n = len(y)
    if a.shape != b.shape or a.shape[1] != n:
        raise ValueError(f"a {a.shape} and b {b.shape} must both be (R, {n})")

    def difference(counts: np.ndarray) -> np.ndarray:
        return np.mean(
            [
                partial_auc_counts(y, ar, counts, max_fpr) - partial_auc_counts(y, br, counts, max_fpr)
                for ar, br in zip(a, b)
            ],
            axis=0,
        )

    def statistic(positives, negatives, axis=-1):
        return difference(_counts(np.concatenate([positives, negatives], axis=-1), n))

    res = stats.bootstrap(
        (np.flatnonzero(y == 1), np.flatnonzero(y == 0)),
        statistic,
        n_resamples=n_boot,
        vectorized=True,
        paired=False,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return {
        "diff": float(difference(np.ones((1, n)))[0]),
        "se": float(res.standard_error),
        "replicates": np.asarray(res.bootstrap_distribution),
        "n": n,
    }
