"""The reproduction report's figures (matplotlib, PNG): graspbench's numbers with 95 % intervals,
the thesis' as black markers where its text gives them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from experiments.reproduce import thesis
from experiments.reproduce.findings import (
    ONE_SHOT,
    by_tag,
    estimate,
    level_mean,
    level_scores,
    noise_variant,
    thesis_level,
)
from experiments.reproduce.plan import CHAPTER5_TASKS, OBJECTS, POSE_NOISE, hierarchy_tasks
from graspbench.harness.evaluate import PARTIAL
from graspbench.utils.plotting import pyplot

VARIANTS = ("tactile", "pose", "tactile+pose")


def _bars(ax, groups: list[str], series: dict[str, list], ylabel: str, marks: list | None = None) -> None:
    width = 0.8 / len(series)
    x = np.arange(len(groups))
    for i, (name, ests) in enumerate(series.items()):
        means = [e.mean for e in ests]
        err = np.array([[e.mean - e.interval()[0], e.interval()[1] - e.mean] for e in ests]).T
        ax.bar(x + (i - (len(series) - 1) / 2) * width, means, width, yerr=err, capsize=2, label=name)
    for xi, m in zip(x, marks or []):  # the j-th mark sits on the j-th series' bar
        for j, value in enumerate(np.atleast_1d(m)):
            ax.plot(
                xi + (j - (len(series) - 1) / 2) * width,
                value,
                "k_",
                ms=14,
                mew=2,
                label="thesis" if xi == 0 and j == 0 else None,
            )
    ax.set_xticks(x, groups, rotation=20)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0.3, 1.0)
    ax.axhline(0.5, color="grey", lw=0.5, ls=":")
    ax.legend(fontsize=7, loc="lower right")


def hierarchy(records: dict, out: Path) -> Path:
    plt = pyplot()
    levels = hierarchy_tasks()
    series = {}
    for p in (*ONE_SHOT, "floor-joints"):
        per = level_scores(records, p)
        series[p] = [level_mean(per[lv]) for lv in levels]
    fig, ax = plt.subplots(figsize=(5, 3.2))
    _bars(
        ax,
        ["level 1 (root)", "level 2", "level 3"],
        series,
        "balanced accuracy (mean of objects)",
        [thesis_level(lv) for lv in levels],
    )
    ax.set_title("Information hierarchy (table 3.4)", fontsize=9)
    return _save(fig, out / "hierarchy.png")


def pose_touch(records: dict, out: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.2))
    runs = {v: [records[f"sim-pose-touch-{o}-klr-{v}"] for o in OBJECTS] for v in VARIANTS}
    series = {v: [estimate(r) for r in rs] for v, rs in runs.items()}
    series["floor-joints"] = [estimate(records[f"sim-pose-touch-{o}-floor-joints"]) for o in OBJECTS]
    _bars(ax, list(OBJECTS), series, "balanced accuracy")
    ax.set_title("Touch, pose, both (figure 4.11)", fontsize=9)
    return _save(fig, out / "pose_touch.png")


def roc(records: dict, out: Path) -> Path:
    """Figure 4.12's counterpart: mean ROC over the folds of the three variants, per object."""
    from graspbench.harness.plots import mean_roc

    def draw(ax, o):
        for v in VARIANTS:
            fpr, tpr, _ = mean_roc(records[f"sim-pose-touch-{o}-klr-{v}"])
            ax.plot(fpr, tpr, label=v)
        ax.plot([0, 1], [0, 1], ":", color="grey")

    return _per_object(
        draw,
        "false-positive rate",
        "true-positive rate",
        "Mean ROC of touch, pose and both (figure 4.12)",
        out / "pose_touch_roc.png",
    )


def _per_object(draw, xlabel: str, ylabel: str, title: str, path: Path, legend: bool = True) -> Path:
    """One panel per object in a row, ``draw(ax, object)`` filling each."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(OBJECTS), figsize=(12, 2.8), sharey=True)
    for ax, o in zip(axes, OBJECTS):
        draw(ax, o)
        ax.set_title(o, fontsize=9)
        ax.set_xlabel(xlabel)
    axes[0].set_ylabel(ylabel)
    if legend:
        axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    return _save(fig, path)


def confidence(records: dict, out: Path) -> Path:
    """Figure 4.13's counterpart: P(stable) of the stable and the unstable test grasps, per variant."""

    def draw(ax, o):
        for i, v in enumerate(VARIANTS):
            units = [u for u in records[f"sim-pose-touch-{o}-klr-{v}"]["units"] if u["status"] == "ok"]
            y = np.concatenate([u["y"] for u in units])
            p = np.concatenate([u["p"] for u in units]).astype(float)
            parts = ax.violinplot(
                [p[y == 1], p[y == 0]], positions=[i - 0.18, i + 0.18], widths=0.32, showextrema=False
            )
            for body, colour in zip(parts["bodies"], ("tab:green", "tab:red")):
                body.set_facecolor(colour)
        ax.set_xticks(range(len(VARIANTS)), VARIANTS, rotation=20)
        ax.set_ylim(0, 1)

    return _per_object(
        draw,
        "green: stable, red: unstable",
        "P(stable)",
        "Probability scores of the test grasps (figure 4.13)",
        out / "confidence.png",
        legend=False,
    )


def sample_size(records: dict, out: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for p in (*ONE_SHOT, "hmm", "floor-joints"):
        curve = by_tag(records[f"sim-sample-size-{p}"])
        sizes = sorted(curve, key=int)
        means = [np.nanmean(list(curve[s].values())) for s in sizes]
        ax.plot([int(s) for s in sizes], means, marker="o", label=p, ls=":" if p.startswith("floor") else "-")
    ax.set_xscale("log")
    ax.set_xlabel("training grasps per class")
    ax.set_ylabel("balanced accuracy")
    ax.axhline(0.5, color="grey", lw=0.5, ls=":")
    ax.legend(fontsize=7)
    ax.set_title("Sample size (tables 3.1, 3.6)", fontsize=9)
    return _save(fig, out / "sample_size.png")


def pose_noise(records: dict, out: Path) -> Path:
    levels = [0.0, *POSE_NOISE]

    def draw(ax, o):
        for v in ("pose", "tactile+pose"):
            r = records[f"sim-pose-touch-{o}-klr-{v}"]
            ests = [estimate(r, variant=None if x == 0 else noise_variant(x)) for x in levels]
            lo, hi = np.array([e.interval() for e in ests]).T
            ax.plot(levels, [e.mean for e in ests], marker="o", label=v)
            ax.fill_between(levels, lo, hi, alpha=0.2)
        ax.axhline(0.5, color="grey", lw=0.5, ls=":")

    return _per_object(
        draw, "noise (mm = °)", "balanced accuracy", "Noisy pose estimates (figure 4.14)", out / "pose_noise.png"
    )


def partial(records: dict, out: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.2))
    targets = [records[f"{n}-bn"]["task"]["target"] for n in CHAPTER5_TASKS]
    marks = [[m for m, _ in thesis.TABLE_5_2[t]] if t in thesis.TABLE_5_2 else [np.nan] * 4 for t in targets]
    series = {
        "KLR full": [estimate(records[f"{n}-klr-full"]) for n in CHAPTER5_TASKS],
        "KLR partial": [estimate(records[f"{n}-klr-partial"]) for n in CHAPTER5_TASKS],
        "BN full": [estimate(records[f"{n}-bn"]) for n in CHAPTER5_TASKS],
        "BN partial": [estimate(records[f"{n}-bn"], variant=PARTIAL) for n in CHAPTER5_TASKS],
    }
    _bars(ax, targets, series, "AUC", marks)
    ax.set_title("Full and partial observation (table 5.2)", fontsize=9)
    return _save(fig, out / "partial.png")


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


def all_figures(records: dict, out: Path) -> list[Path]:
    return [
        hierarchy(records, out),
        pose_touch(records, out),
        roc(records, out),
        pose_noise(records, out),
        partial(records, out),
        confidence(records, out),
        sample_size(records, out),
    ]
