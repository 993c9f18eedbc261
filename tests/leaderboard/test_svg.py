"""The entry page's inline figures draw the numbers of the matplotlib ones (leaderboard.svg)."""

from __future__ import annotations

import re

import numpy as np

from leaderboard import svg


def _record(y, p):
    return {"units": [{"status": "ok", "y": np.asarray(y), "p": np.asarray(p, float)}]}


def _points(markup: str) -> list[list[tuple[float, float]]]:
    return [
        [tuple(map(float, xy.split(","))) for xy in pts.split()]
        for pts in re.findall(r"<polyline points='([^']+)'", markup)
    ]


def test_a_perfect_ranking_draws_its_roc_through_the_top_left_corner():
    corner = (float(svg.L), float(svg.T))  # FPR 0, TPR 1
    perfect = svg.roc(_record([0, 0, 1, 1], [0.1, 0.2, 0.8, 0.9]))
    assert corner in _points(perfect)[-1]
    reversed_ = svg.roc(_record([0, 0, 1, 1], [0.9, 0.8, 0.2, 0.1]))  # every stable ranked below: no corner
    assert corner not in _points(reversed_)[-1]


def test_the_histograms_put_each_class_where_its_probabilities_are():
    y = np.array([1] * 50 + [0] * 50)
    p = np.r_[np.full(50, 0.93), np.full(50, 0.07)]
    stable, unstable = _points(svg.p_stable(_record(y, p)))[:2]
    x_of_peak = lambda pts: max(pts, key=lambda xy: -xy[1])[0]  # noqa: E731 (smallest y on screen: highest)
    assert (
        x_of_peak(stable)
        >= svg.L + 0.9 * (svg.W - svg.L - svg.R)
        > svg.L + 0.1 * (svg.W - svg.L - svg.R)
        >= x_of_peak(unstable)
    )


def test_a_calibrated_predictor_draws_its_reliability_on_the_diagonal():
    rng = np.random.default_rng(0)
    p = rng.uniform(size=20000)
    y = (rng.uniform(size=p.size) < p).astype(int)
    diagonal, curve = _points(svg.reliability(_record(y, p)))
    (x0, y0), (x1, y1) = diagonal
    for x, yy in curve:  # every bin's dot within 5 px (0.03) of the diagonal
        assert abs(yy - (y0 + (x - x0) * (y1 - y0) / (x1 - x0))) < 5
    _, bent = _points(svg.reliability(_record(y, p**3)))  # overconfident in "unstable": off the diagonal
    assert max(abs(yy - (y0 + (x - x0) * (y1 - y0) / (x1 - x0))) for x, yy in bent) > 20
    assert len(svg.entry_figures(_record(y, p))) == 4


def test_a_learning_curve_and_pose_noise_are_drawn_where_the_record_has_them(monkeypatch):
    def score(mean):
        return {"accuracy": {"mean": mean, "std": 0.02}, "balanced_accuracy": {"mean": mean, "std": 0.02}}

    base = _record([0, 1, 0, 1], [0.2, 0.8, 0.3, 0.7])
    curve = {
        **base,
        "task": {"protocol": {"kind": "learning_curve"}, "main_score": "balanced_accuracy"},
        "run": {"variants": []},
    }
    summaries = {"10": score(0.6), "50": score(0.7), "100": score(0.8)}
    noisy = {
        **base,
        "task": {"protocol": {"kind": "rdcv"}, "main_score": "balanced_accuracy"},
        "run": {"variants": [["pose-5", 5.0, 5.0], ["pose-10", 10.0, 10.0]]},
        "variant_summary": {"pose-5": {"": score(0.7)}, "pose-10": {"": score(0.6)}},
    }
    monkeypatch.setattr(svg, "summary", lambda r: summaries if r is curve else {"": score(0.8)})
    figures = svg.entry_figures(curve)
    assert list(figures) == ["roc", "p_stable", "log_odds", "reliability", "learning_curve"]
    (line,) = [p for p in _points(figures["learning_curve"]) if len(p) == 3]  # the mean over 3 sizes
    assert line[0][1] > line[1][1] > line[2][1]  # rising: higher on screen is a smaller y
    figures = svg.entry_figures(noisy)
    assert "pose_noise" in figures and "learning_curve" not in figures
    (line,) = [p for p in _points(figures["pose_noise"]) if len(p) == 3]  # 0, 5 and 10 mm
    assert line[0][1] < line[1][1] < line[2][1]  # falling with the noise
