"""An entry page's figures as inline SVG: mean ROC, P(stable), log-odds and reliability.

The same figures :func:`graspbench.harness.plots.plot_records` draws with matplotlib, from the same
numbers (:func:`~graspbench.harness.plots.mean_roc`, :func:`~graspbench.harness.plots.pooled`,
:func:`~graspbench.harness.plots.reliability_points`), as vector markup in the page. Written here
because matplotlib spends about 0.12 s on a figure (layout, rasterising, PNG encoding): the shipped
page's 880 took 2 min 5 s of its build, which these polylines draw in about 6 s
(``benchmarks/page_build.py``); a browser
charting library would add a bundle the page does not otherwise need. Axes are fixed ([0, 1], or
the data's range for log-odds and densities), with three ticks each: enough to read a curve's
shape and a threshold, not a substitute for ``graspbench plot``.
"""

from __future__ import annotations

import html

import numpy as np

from graspbench.harness.plots import logit, mean_roc, pooled, reliability_points
from graspbench.harness.results import summary

W, H = 330, 250  # the figure
L, R, T, B = 46, 10, 24, 40  # margins: left (tick labels), right, top (title), bottom (ticks, x label)
STABLE, UNSTABLE, GREY = "#1f77b4", "#d62728", "#999999"


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def _chart(title: str, xlabel: str, ylabel: str, xlim, ylim, body) -> str:
    """One figure: axes box, ticks, labels, and ``body(sx, sy)``'s marks in data coordinates."""
    (x0, x1), (y0, y1) = xlim, ylim
    pw, ph = W - L - R, H - T - B

    def sx(x):
        return L + (np.asarray(x, float) - x0) / ((x1 - x0) or 1) * pw

    def sy(y):
        return T + ph - (np.asarray(y, float) - y0) / ((y1 - y0) or 1) * ph

    ticks = []
    for v in (x0, (x0 + x1) / 2, x1):
        ticks.append(f"<text x='{sx(v):.1f}' y='{T + ph + 14}' text-anchor='middle'>{_fmt(v)}</text>")
    for v in (y0, (y0 + y1) / 2, y1):
        ticks.append(f"<text x='{L - 4}' y='{sy(v) + 4:.1f}' text-anchor='end'>{_fmt(v)}</text>")
    return (
        f"<svg class=figure role=img aria-label='{html.escape(title)}' width='{W}' height='{H}' "
        f"viewBox='0 0 {W} {H}' xmlns='http://www.w3.org/2000/svg' font-size='10' font-family='sans-serif'>"
        f"<title>{html.escape(title)}</title>"
        f"<text x='{W / 2}' y='14' text-anchor='middle' font-size='11'>{html.escape(title)}</text>"
        f"<rect x='{L}' y='{T}' width='{pw}' height='{ph}' fill='none' stroke='#333'/>"
        + "".join(ticks)
        + f"<text x='{L + pw / 2}' y='{H - 6}' text-anchor='middle'>{html.escape(xlabel)}</text>"
        f"<text transform='translate(11 {T + ph / 2}) rotate(-90)' text-anchor='middle'>{html.escape(ylabel)}</text>"
        + body(sx, sy)
        + "</svg>"
    )


def _line(sx, sy, x, y, colour, *, dash: str = "", marker: bool = False) -> str:
    keep = np.isfinite(np.asarray(y, float))
    x, y = np.asarray(x, float)[keep], np.asarray(y, float)[keep]
    if not len(x):
        return ""
    points = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(sx(x), sy(y)))
    dashes = f" stroke-dasharray='{dash}'" if dash else ""
    dots = "".join(f"<circle cx='{a:.1f}' cy='{b:.1f}' r='2.5' fill='{colour}'/>" for a, b in zip(sx(x), sy(y)))
    return f"<polyline points='{points}' fill='none' stroke='{colour}' stroke-width='1.5'{dashes}/>" + (
        dots if marker else ""
    )


def _legend(items: list[tuple[str, str, str]]) -> str:
    out = []
    for i, (label, colour, dash) in enumerate(items):
        y = T + 12 + 13 * i
        dashes = f" stroke-dasharray='{dash}'" if dash else ""
        out.append(
            f"<line x1='{L + 8}' y1='{y - 3}' x2='{L + 26}' y2='{y - 3}' stroke='{colour}' stroke-width='1.5'{dashes}/>"
            f"<text x='{L + 30}' y='{y}'>{html.escape(label)}</text>"
        )
    return "".join(out)


def roc(record: dict) -> str:
    fpr, tpr, sd = mean_roc(record)

    def body(sx, sy):
        if not np.isfinite(tpr).any():
            return f"<text x='{W / 2}' y='{H / 2}' text-anchor='middle'>no fold with both classes</text>"
        hi, lo = np.clip(tpr + sd, 0, 1), np.clip(tpr - sd, 0, 1)
        band = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(sx(np.r_[fpr, fpr[::-1]]), sy(np.r_[hi, lo[::-1]])))
        return (
            f"<polygon points='{band}' fill='{STABLE}' fill-opacity='0.2' stroke='none'/>"
            + _line(sx, sy, [0, 1], [0, 1], GREY, dash="2 3")
            + _line(sx, sy, [0.05, 0.05], [0, 1], GREY, dash="1 2")
            + _line(sx, sy, fpr, tpr, STABLE)
        )

    return _chart("mean ROC +- 1 std", "false positive rate", "true positive rate", (0, 1), (0, 1), body)


def _histograms(title: str, xlabel: str, y: np.ndarray, values: np.ndarray, edges: np.ndarray) -> str:
    densities = {}
    for cls in (1, 0):
        v = values[y == cls]
        densities[cls] = np.histogram(v, bins=edges, density=True)[0] if len(v) else np.zeros(len(edges) - 1)
    top = max(float(max(d.max() for d in densities.values())), 1e-9)

    def body(sx, sy):
        marks = ""
        for cls, colour, dash in ((1, STABLE, ""), (0, UNSTABLE, "4 2")):
            x = np.repeat(edges, 2)[1:-1]  # a step outline, as matplotlib's histtype="step"
            marks += _line(
                sx, sy, np.r_[edges[0], x, edges[-1]], np.r_[0, np.repeat(densities[cls], 2), 0], colour, dash=dash
            )
        return marks + _legend([("stable", STABLE, ""), ("unstable", UNSTABLE, "4 2")])

    return _chart(title, xlabel, "density", (float(edges[0]), float(edges[-1])), (0, top * 1.1), body)


def p_stable(record: dict) -> str:
    y, p = pooled(record)
    return _histograms("P(stable) of test grasps", "P(stable)", y, p, np.linspace(0, 1, 21))


def log_odds(record: dict) -> str:
    y, p = pooled(record)
    v = logit(p)
    lo, hi = (float(v.min()), float(v.max())) if len(v) else (-1.0, 1.0)
    edges = np.linspace(lo, hi if hi > lo else lo + 1, 31)
    return _histograms("log-likelihood ratio of test grasps", "log-odds of stable", y, v, edges)


def reliability(record: dict) -> str:
    centers = reliability_points(record)

    def body(sx, sy):
        marks = _line(sx, sy, [0, 1], [0, 1], GREY, dash="2 3")
        return marks + (_line(sx, sy, centers[:, 0], centers[:, 1], STABLE, marker=True) if len(centers) else "")

    return _chart("reliability", "predicted P(stable)", "fraction stable", (0, 1), (0, 1), body)


def _band_chart(title: str, xlabel: str, ylabel: str, x, mean, sd, *, bars: bool = False) -> str:
    """A mean with +-1 std over ``x``: a band (a learning curve) or error bars (pose noise)."""
    x, mean, sd = (np.asarray(v, float) for v in (x, mean, sd))
    lo_x, hi_x = (float(x.min()), float(x.max())) if len(x) else (0.0, 1.0)

    def body(sx, sy):
        if not len(x):
            return ""
        hi, lo = np.clip(mean + sd, 0, 1), np.clip(mean - sd, 0, 1)
        if bars:
            spread = "".join(
                f"<line x1='{a:.1f}' y1='{b:.1f}' x2='{a:.1f}' y2='{c:.1f}' stroke='{STABLE}'/>"
                for a, b, c in zip(sx(x), sy(hi), sy(lo))
            )
        else:
            pts = " ".join(f"{a:.1f},{b:.1f}" for a, b in zip(sx(np.r_[x, x[::-1]]), sy(np.r_[hi, lo[::-1]])))
            spread = f"<polygon points='{pts}' fill='{STABLE}' fill-opacity='0.2' stroke='none'/>"
        return (
            spread
            + _line(sx, sy, [lo_x, hi_x], [0.5, 0.5], GREY, dash="2 3")
            + _line(sx, sy, x, mean, STABLE, marker=True)
        )

    return _chart(title, xlabel, ylabel, (lo_x, hi_x if hi_x > lo_x else lo_x + 1), (0, 1), body)


def learning_curve(record: dict) -> str:
    s, metric = summary(record), record["task"]["main_score"]
    sizes = sorted((t for t in s if t), key=int)
    return _band_chart(
        "learning curve",
        "training grasps per class",
        metric,
        [int(t) for t in sizes],
        [s[t][metric]["mean"] for t in sizes],
        [s[t][metric]["std"] for t in sizes],
    )


def pose_noise(record: dict) -> str:
    s = summary(record)
    tag = next(iter(s))  # "" (all folds), or the smallest training size of a learning curve
    levels = [(0.0, s[tag]["accuracy"])] + [
        (mm, record["variant_summary"][name][tag]["accuracy"]) for name, mm, _deg in record["run"]["variants"]
    ]
    x, mean, sd = zip(*((mm, v["mean"], v["std"]) for mm, v in levels))
    return _band_chart("accuracy under pose noise", "pose noise (mm and deg)", "accuracy", x, mean, sd, bars=True)


FIGURES = {"roc": roc, "p_stable": p_stable, "log_odds": log_odds, "reliability": reliability}


def entry_figures(record: dict) -> dict[str, str]:
    """Each figure of an entry page by name, as an ``<svg>`` element: the four of every record, and, as
    :func:`~graspbench.harness.plots.plot_records` draws them, the learning curve of a learning-curve
    task and the accuracy under pose noise of a record run with it."""
    out = {name: draw(record) for name, draw in FIGURES.items()}
    if record.get("task", {}).get("protocol", {}).get("kind") == "learning_curve":
        out["learning_curve"] = learning_curve(record)
    variants = record.get("run", {}).get("variants") or []
    if variants and all(isinstance(v, list | tuple) and len(v) == 3 for v in variants):  # (name, mm, deg)
        out["pose_noise"] = pose_noise(record)
    return out
