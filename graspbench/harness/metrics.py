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
    bounds: tuple[float, float] = (0.0, 1.0)  # the values the score can take (an interval is shown within them)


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
            bounds=(0.0, float("inf")),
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


def many_fold_scores(ys, preds, ps, names=None) -> dict[str, np.ndarray]:
    """Every metric (or those ``names``) of many test folds at once: ``{metric: array, one value a fold}``.

    The same numbers as :func:`fold_scores` fold by fold (to 1e-12; tested against scikit-learn on
    random folds and on every shipped record), computed over all folds together with segment sums
    (:func:`numpy.bincount`) on one sort, where scikit-learn's metrics validate and sort each fold
    anew: a record's hundreds of folds in milliseconds. Written by hand because no maintained
    library scores many ROC curves in one call. ROC AUC is the Mann-Whitney statistic with midranks
    (equal to scikit-learn's trapezoid); TPR at FPR <= 5 % reads scikit-learn's ROC curve,
    ``drop_intermediate`` included (a collinear point it drops is not a threshold it offers).
    """
    names = list(METRICS) if names is None else list(names)
    k = len(ys)
    lengths = np.fromiter((len(y) for y in ys), int, k)
    if not k:
        return {m: np.zeros(0) for m in names}
    seg = np.repeat(np.arange(k), lengths)
    y = np.concatenate([np.asarray(v) for v in ys]).astype(int) if lengths.sum() else np.zeros(0, int)
    if not np.isin(y, (0, 1)).all():
        raise ValueError("labels must be 0 or 1")
    n = np.where(lengths > 0, lengths, np.nan)  # an empty fold scores NaN, as scikit-learn's metrics refuse it
    pos = np.bincount(seg, weights=y == 1, minlength=k)
    neg = np.bincount(seg, weights=y == 0, minlength=k)
    two = (pos > 0) & (neg > 0)
    out: dict[str, np.ndarray] = {}
    nan = np.full(k, np.nan)
    if any(METRICS[m].needs == "label" for m in names):
        pred = _joined(preds, lengths, "predicted classes").astype(int)
        with np.errstate(invalid="ignore", divide="ignore"):
            tpr = np.where(pos > 0, np.bincount(seg, weights=(y == 1) & (pred == 1), minlength=k) / pos, np.nan)
            tnr = np.where(neg > 0, np.bincount(seg, weights=(y == 0) & (pred == 0), minlength=k) / neg, np.nan)
            labels = {
                "accuracy": np.bincount(seg, weights=y == pred, minlength=k) / n,
                "tpr": tpr,
                "tnr": tnr,
                # np.nanmean of the two rates: their mean, or the one defined
                "balanced_accuracy": np.where(np.isnan(tpr), tnr, np.where(np.isnan(tnr), tpr, (tpr + tnr) / 2)),
            }
        out.update({m: labels[m] for m in names if m in labels})
    wanted = [m for m in names if METRICS[m].needs == "proba"]
    if not wanted:
        return out
    p = _joined(ps, lengths, "P(stable)").astype(float)
    if not np.isfinite(p).all():
        raise ValueError("P(stable) holds a NaN or an infinity")  # scikit-learn's metrics refuse it too
    if "brier" in wanted:
        out["brier"] = np.bincount(seg, weights=(p - y) ** 2, minlength=k) / n
    if "log_loss" in wanted:
        q = np.clip(p, 1e-15, 1 - 1e-15)
        out["log_loss"] = -np.bincount(seg, weights=np.where(y == 1, np.log(q), np.log1p(-q)), minlength=k) / n
    if "ece" in wanted:
        bins = np.minimum((p * 10).astype(int), 9)
        if bins.size and bins.min() < 0:
            raise ValueError("P(stable) at or below -0.1: not a probability")  # fold_scores' binning fails there too
        key = seg * 10 + bins
        count = np.bincount(key, minlength=10 * k)
        with np.errstate(invalid="ignore"):
            gap = np.abs(np.bincount(key, weights=y, minlength=10 * k) - np.bincount(key, weights=p, minlength=10 * k))
        # count * |mean(y) - mean(p)| over a bin is |sum(y) - sum(p)|: empty bins add 0
        out["ece"] = np.bincount(np.repeat(np.arange(k), 10), weights=np.where(count > 0, gap, 0.0), minlength=k) / n
    if "roc_auc" in wanted:
        order = np.lexsort((p, seg))  # ascending P(stable) within each fold
        ps_, seg_, y_ = p[order], seg[order], y[order]
        start = np.r_[True, (seg_[1:] != seg_[:-1]) | (ps_[1:] != ps_[:-1])]  # a new tie group
        group = np.cumsum(start) - 1
        first = np.flatnonzero(start)
        last = np.r_[first[1:], len(ps_)] - 1
        offset = np.r_[0, np.cumsum(lengths)][seg_]
        midrank = (first[group] + last[group]) / 2 - offset + 1
        r1 = np.bincount(seg_, weights=midrank * (y_ == 1), minlength=k)
        with np.errstate(invalid="ignore", divide="ignore"):
            out["roc_auc"] = np.where(two, (r1 - pos * (pos + 1) / 2) / (pos * neg), nan)
    if "tpr_at_fpr05" in wanted:
        out["tpr_at_fpr05"] = _tpr_at_fpr_many(seg, lengths, y, p, pos, neg, two, 0.05)
    return {m: out[m] for m in names}


def _joined(arrays, lengths: np.ndarray, what: str) -> np.ndarray:
    """The folds' ``arrays`` end to end, each as long as its fold's labels."""
    got = np.fromiter((len(a) for a in arrays), int, len(arrays))
    if len(got) != len(lengths) or (got != lengths).any():
        raise ValueError(f"{what}: not one value per test episode of each fold")
    return np.concatenate([np.asarray(a) for a in arrays]) if len(arrays) else np.zeros(0)


def _tpr_at_fpr_many(seg, lengths, y, p, pos, neg, two, max_fpr) -> np.ndarray:
    """:func:`tpr_at_fpr` of every fold: scikit-learn's ``roc_curve`` points (distinct thresholds,
    descending, collinear ones dropped, (0, 0) first), the highest TPR with FPR <= ``max_fpr``."""
    k = len(pos)
    order = np.lexsort((-p, seg))  # descending P(stable) within each fold
    ps_, seg_, y_ = p[order], seg[order], y[order]
    end = np.r_[(seg_[1:] != seg_[:-1]) | (ps_[1:] != ps_[:-1]), True]  # the last of a tie group: a threshold
    seg_start = np.r_[0, np.cumsum(lengths)[:-1]]  # where each fold begins, empty ones included
    cum_pos = np.cumsum(y_ == 1)
    cum_neg = np.cumsum(y_ == 0)
    before_pos = np.r_[0, cum_pos][seg_start][seg_]  # counts of the folds before this one
    before_neg = np.r_[0, cum_neg][seg_start][seg_]
    at = np.flatnonzero(end)
    tps = (cum_pos - before_pos)[at].astype(float)
    fps = (cum_neg - before_neg)[at].astype(float)
    gseg = seg_[at]
    # drop_intermediate: keep a fold's first and last threshold and every one where either count
    # bends (second difference != 0); a fold with two thresholds or fewer keeps them all
    same_prev = np.r_[False, gseg[1:] == gseg[:-1]]
    same_next = np.r_[gseg[1:] == gseg[:-1], False]
    inner = same_prev & same_next
    bend = np.zeros(len(at), bool)
    if inner.any():
        i = np.flatnonzero(inner)
        bend[i] = (fps[i + 1] - 2 * fps[i] + fps[i - 1] != 0) | (tps[i + 1] - 2 * tps[i] + tps[i - 1] != 0)
    keep = ~inner | bend
    with np.errstate(invalid="ignore", divide="ignore"):
        fpr = fps / neg[gseg]
        tpr = tps / pos[gseg]
    ok = keep & two[gseg] & (fpr <= max_fpr + 1e-12)
    best = np.zeros(k)  # the curve's (0, 0) point
    np.maximum.at(best, gseg[ok], tpr[ok])
    return np.where(two, best, np.nan)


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
