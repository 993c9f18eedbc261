"""Figures from result records (matplotlib, written to files): the thesis' evaluation plots.

- ``roc``: mean ROC over the outer folds with a +-1 std band (figure 4.12);
- ``p_stable``: distributions of P(stable) for stable and unstable test grasps (figure 4.13);
- ``log_odds``: histograms of logit P(stable), the calibrated log-likelihood ratio of the two-HMM
  classifier (figure 3.8; for other predictors, their log-odds);
- ``reliability``: fraction stable against predicted P(stable), 10 bins;
- ``learning_curve``: main score against training grasps per class (learning-curve tasks);
- ``pose_noise``: accuracy against test-time pose noise (figure 4.14; records run with pose noise).

Every figure overlays all records given (one task), one colour per predictor.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbench.harness.results import summary
from graspbench.utils.plotting import pyplot


def _ok(record):
    return [u for u in record["units"] if u["status"] == "ok"]


def _pooled(record):
    units = _ok(record)
    if not units:
        return np.array([]), np.array([])
    return np.concatenate([u["y"] for u in units]), np.concatenate([u["p"] for u in units])


def mean_roc(record: dict, grid: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """FPR grid, mean TPR and its std over the units with both classes in their test fold."""
    from sklearn.metrics import roc_curve

    grid = np.linspace(0, 1, 101) if grid is None else grid
    curves = []
    for u in _ok(record):
        y = np.asarray(u["y"])
        if len(np.unique(y)) == 2:
            fpr, tpr, _ = roc_curve(y, u["p"])
            curves.append(np.interp(grid, fpr, tpr))
    curves = np.array(curves) if curves else np.full((1, len(grid)), np.nan)
    return grid, curves.mean(0), curves.std(0)


def _name(record):
    return record["predictor"]["name"]


def _roc(ax, records):
    for r in records:
        fpr, tpr, sd = mean_roc(r)
        (line,) = ax.plot(fpr, tpr, label=_name(r))
        ax.fill_between(fpr, np.clip(tpr - sd, 0, 1), np.clip(tpr + sd, 0, 1), color=line.get_color(), alpha=0.2)
    ax.plot([0, 1], [0, 1], ":", color="grey")
    ax.axvline(0.05, color="grey", lw=0.5)
    ax.set(xlabel="false positive rate (unstable accepted)", ylabel="true positive rate", title="mean ROC +- 1 std")


def _hist(ax, records, transform, xlabel, bins):
    for r in records:
        y, p = _pooled(r)
        for cls, style in ((1, "-"), (0, "--")):
            values = transform(p[y == cls])
            ax.hist(
                values,
                bins=bins,
                histtype="step",
                density=True,
                ls=style,
                label=f"{_name(r)}, {'stable' if cls else 'unstable'}",
            )
    ax.set(xlabel=xlabel, ylabel="density")


def reliability_points(record: dict, n_bins: int = 10) -> np.ndarray:
    """``(k, 2)``: mean predicted P(stable) and the fraction stable of each non-empty bin of P(stable)."""
    y, p = _pooled(record)
    b = np.minimum((p * n_bins).astype(int), n_bins - 1)
    return np.array([(p[b == k].mean(), y[b == k].mean()) for k in range(n_bins) if (b == k).any()]).reshape(-1, 2)


def logit(p: np.ndarray) -> np.ndarray:
    """log-odds of P(stable), clipped at 1e-6 from 0 and 1."""
    return np.log(np.clip(p, 1e-6, 1 - 1e-6) / np.clip(1 - p, 1e-6, 1 - 1e-6))


def pooled(record: dict) -> tuple[np.ndarray, np.ndarray]:
    """Labels and P(stable) of every test grasp of the record's finished units, end to end."""
    return _pooled(record)


def _reliability(ax, records):
    edges = np.linspace(0, 1, 11)
    for r in records:
        centers = reliability_points(r)
        if len(centers):
            ax.plot(*centers.T, "o-", label=_name(r))
    ax.plot(edges, edges, ":", color="grey")
    ax.set(xlabel="predicted P(stable)", ylabel="fraction stable", title="reliability")


def _learning(ax, records):
    for r in records:
        s = summary(r)
        sizes = [t for t in s if t]
        metric = r["task"]["main_score"]
        mean = np.array([s[t][metric]["mean"] for t in sizes])
        sd = np.array([s[t][metric]["std"] for t in sizes])
        x = np.array([int(t) for t in sizes])
        (line,) = ax.plot(x, mean, "o-", label=_name(r))
        ax.fill_between(x, mean - sd, mean + sd, color=line.get_color(), alpha=0.2)
    ax.set(xlabel="training grasps per class", ylabel=records[0]["task"]["main_score"], title="learning curve")


def _noise(ax, records):
    for r in records:
        tag = next(iter(summary(r)))  # "" (all folds), or the smallest training size of a learning curve
        levels = [(0.0, summary(r)[tag]["accuracy"])]
        for name, mm, _deg in r["run"]["variants"]:
            levels.append((mm, r["variant_summary"][name][tag]["accuracy"]))
        x = np.array([mm for mm, _ in levels])
        mean = np.array([s["mean"] for _, s in levels])
        sd = np.array([s["std"] for _, s in levels])
        ax.errorbar(x, mean, yerr=sd, marker="o", capsize=3, label=_name(r))
    ax.axhline(0.5, color="grey", ls=":")
    ax.set(xlabel="pose noise (mm and deg)", ylabel="accuracy", title="accuracy under pose noise")


def plot_records(records: list[dict], out: str | Path, *, fmt: str = "png") -> list[Path]:
    """Write every figure that the records support; returns the files written."""
    plt = pyplot()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    task = records[0]["task"]["name"]
    figures = {
        "roc": _roc,
        "p_stable": lambda ax, rs: (
            _hist(ax, rs, lambda p: p, "P(stable)", np.linspace(0, 1, 21)),
            ax.set_title("P(stable) of test grasps"),
        ),
        "log_odds": lambda ax, rs: (
            _hist(ax, rs, logit, "log-odds of stable (calibrated log-likelihood ratio)", 30),
            ax.set_title("log-likelihood ratio of test grasps"),
        ),
        "reliability": _reliability,
    }
    if records[0]["task"]["protocol"].get("kind") == "learning_curve":
        figures["learning_curve"] = _learning
    if any(r["run"]["variants"] for r in records):
        figures["pose_noise"] = lambda ax, rs: _noise(ax, [r for r in rs if r["run"]["variants"]])
    written = []
    for name, draw in figures.items():
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        draw(ax, records)
        ax.legend(fontsize=7)
        fig.suptitle(task, fontsize=9)
        fig.tight_layout()
        path = out / f"{task}-{name}.{fmt}"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


def plot_tradeoff(curves: dict[str, list[dict]], points: dict[str, dict], out: str | Path) -> Path:
    """The closed loop's trade-off: drops per 100 lifts against grasps per successful lift.

    ``curves``: per gating predictor, the threshold sweep (:func:`experiments.closed_loop.sweep`);
    ``points``: single policies (open loop, oracle) as one marker each.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, rows in curves.items():
        finite = [r for r in rows if np.isfinite(r["attempts_per_success"])]
        ax.plot(
            [r["attempts_per_success"] for r in finite],
            [r["drops_per_100_lifts"] for r in finite],
            "o-",
            ms=3,
            label=f"{name} (threshold swept)",
        )
    for (name, r), marker in zip(points.items(), "s^Dv"):
        ax.plot([r["attempts_per_success"]], [r["drops_per_100_lifts"]], marker, ms=9, label=name)
    ax.set_xscale("log")  # a high threshold spends grasps by the hundred
    ax.set_xlabel("grasps per successful lift")
    ax.set_ylabel("drops per 100 lifts")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(out)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
