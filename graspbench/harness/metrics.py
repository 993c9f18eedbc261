"""Scores of one test fold, their spread over repeats, and the corrected resampled t-test.

Label metrics (accuracy, balanced accuracy, TPR, TNR) read the predicted classes; probability
metrics (ROC AUC, log loss, Brier, expected calibration error, TPR at FPR <= 5 %) read P(stable).
"Positive" is *stable* throughout: a false positive is an unstable grasp accepted as stable, the
error that drops the object, hence ``tpr_at_fpr05``.

Examples
--------
>>> import numpy as np
>>> y = np.array([0, 0, 1, 1]); p = np.array([0.1, 0.6, 0.7, 0.9])
>>> round(fold_scores(y, (p > 0.5).astype(int), p)["accuracy"], 2)
0.75
>>> round(float(corrected_ttest([0.8, 0.7, 0.9], [0.6, 0.6, 0.7], test_fraction=0.2)["t"]), 2)
3.78
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import stats
from sklearn import metrics as skm


@dataclass(frozen=True)
class Metric:
    name: str
    needs: str  # "label" or "proba": which prediction the score reads
    fn: Callable[[np.ndarray, np.ndarray], float]
    greater_is_better: bool = True
    doc: str = ""


def _rate(y, pred, cls):
    mask = y == cls
    return float(np.mean(pred[mask] == cls)) if mask.any() else float("nan")


def _two_classes(fn):
    def wrapped(y, p):
        return float(fn(y, p)) if len(np.unique(y)) == 2 else float("nan")

    return wrapped


def tpr_at_fpr(y: np.ndarray, p: np.ndarray, max_fpr: float = 0.05) -> float:
    """The highest true-positive rate of any threshold whose false-positive rate is <= ``max_fpr``."""
    if len(np.unique(y)) != 2:
        return float("nan")
    fpr, tpr, _ = skm.roc_curve(y, p)
    return float(tpr[fpr <= max_fpr + 1e-12].max())


def expected_calibration_error(y: np.ndarray, p: np.ndarray, n_bins: int = 10) -> float:
    """Frequency-weighted |accuracy - confidence| over equal-width bins of P(stable) (Naeini 2015)."""
    bins = np.minimum((np.asarray(p) * n_bins).astype(int), n_bins - 1)
    total = 0.0
    for b in np.unique(bins):
        m = bins == b
        total += m.sum() * abs(float(np.mean(y[m])) - float(np.mean(p[m])))
    return total / len(y)


METRICS: dict[str, Metric] = {
    m.name: m
    for m in (
        Metric("accuracy", "label", lambda y, pred: float(np.mean(y == pred)), doc="fraction classified correctly"),
        Metric(
            "balanced_accuracy",
            "label",
            lambda y, pred: float(np.nanmean([_rate(y, pred, 0), _rate(y, pred, 1)])),
            doc="mean of TPR and TNR",
        ),
        Metric("tpr", "label", lambda y, pred: _rate(y, pred, 1), doc="stable grasps predicted stable"),
        Metric("tnr", "label", lambda y, pred: _rate(y, pred, 0), doc="unstable grasps predicted unstable"),
        Metric("roc_auc", "proba", _two_classes(skm.roc_auc_score), doc="area under the ROC curve"),
        Metric(
            "log_loss",
            "proba",
            lambda y, p: float(skm.log_loss(y, np.clip(p, 1e-15, 1 - 1e-15), labels=[0, 1])),
            greater_is_better=False,
            doc="mean negative log-likelihood",
        ),
        Metric(
            "brier",
            "proba",
            lambda y, p: float(np.mean((p - y) ** 2)),
            greater_is_better=False,
            doc="mean squared error of P(stable)",
        ),
        Metric(
            "ece",
            "proba",
            expected_calibration_error,
            greater_is_better=False,
            doc="expected calibration error, 10 bins",
        ),
        Metric("tpr_at_fpr05", "proba", tpr_at_fpr, doc="TPR at the best threshold with FPR <= 5%"),
    )
}


def get_metric(name: str) -> Metric:
    try:
        return METRICS[name]
    except KeyError:
        raise KeyError(f"unknown metric {name!r}; known: {', '.join(METRICS)}") from None


def fold_scores(y: np.ndarray, pred: np.ndarray, p_stable: np.ndarray) -> dict[str, float]:
    """Every metric of one test fold."""
    y, pred, p_stable = np.asarray(y), np.asarray(pred), np.asarray(p_stable, float)
    return {m.name: m.fn(y, pred if m.needs == "label" else p_stable) for m in METRICS.values()}


def summarise(values) -> dict[str, float]:
    """Mean, standard deviation and a 95 % percentile interval of per-repeat (or per-fold) scores."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if not len(v):
        return {"mean": float("nan"), "std": float("nan"), "low": float("nan"), "high": float("nan"), "n": 0}
    low, high = np.percentile(v, [2.5, 97.5])
    return {
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
        "low": float(low),
        "high": float(high),
        "n": int(len(v)),
    }


def corrected_ttest(a, b, *, test_fraction: float) -> dict[str, float]:
    """Nadeau & Bengio's (2003) corrected resampled t-test of paired scores on the same splits.

    The naive paired t-test treats the J resampled scores as independent; they are not (training
    sets overlap), so the variance is inflated by (1/J + n_test/n_train) instead of 1/J.
    ``test_fraction`` is n_test / (n_train + n_test) of one split.
    """
    d = np.asarray(a, float) - np.asarray(b, float)
    d = d[np.isfinite(d)]
    J = len(d)
    if J < 2:
        return {"t": float("nan"), "p": float("nan"), "mean_diff": float(d.mean()) if J else float("nan"), "n": J}
    ratio = test_fraction / (1 - test_fraction)
    var = d.var(ddof=1)
    if var == 0:
        t = float("inf") * np.sign(d.mean()) if d.mean() else 0.0
    else:
        t = d.mean() / np.sqrt((1 / J + ratio) * var)
    p = float(2 * stats.t.sf(abs(t), df=J - 1)) if np.isfinite(t) else 0.0
    return {"t": float(t), "p": p, "mean_diff": float(d.mean()), "n": J}
