"""The inner loop: choose a predictor's hyperparameters on training episodes alone.

A predictor declares its grid as a class attribute ``param_grid`` (a dict of lists, or a list of
them, as ``GridSearchCV`` takes it). The choice is GridSearchCV's: the grid point with the best
mean inner-fold score of the task's main metric, the first in grid order on a tie, so the
harness and ``GridSearchCV(..., scoring=<the same metric>)`` agree point for point.

A predictor may also offer a faster way to the same numbers, declared on its card as the
capability ``search_predict``: a public method

    search_predict(X, y, folds, grid, method) -> ndarray of shape (len(grid), len(X))

returning, for every grid point, the out-of-fold ``predict`` labels (``method="predict"``) or
P(stable) (``method="predict_proba"``) over the inner ``folds``. It must equal fitting a clone
per grid point and fold; it exists so that work that does not depend on the swept parameter (a
Gram matrix across regularisation values) is done once. ``check_predictor`` tests exactly that
equality (:func:`graspbench.predictors.checks.check_search_predict`).

Examples
--------
>>> from graspbench.predictors.contract import grid_points
>>> grid_points({"C": [1, 10], "gamma": [0.1]})
[{'C': 1, 'gamma': 0.1}, {'C': 10, 'gamma': 0.1}]
"""

from __future__ import annotations

import numpy as np
from sklearn.base import clone

from graspbench.harness.metrics import Metric
from graspbench.predictors.contract import declared_grid, has_capability, predict_column


def out_of_fold(predictor, X, y, folds, grid: list[dict], method: str) -> np.ndarray:
    """``(len(grid), len(X))`` out-of-fold predictions: the predictor's ``search_predict`` where its card
    declares it, else a clone fitted per grid point and fold.

    As ``GridSearchCV(error_score=np.nan)``: a grid point whose fit or prediction raises on an inner
    fold gets NaN there (and so ranks last) instead of failing the whole unit. A declared
    ``search_predict`` that raises fails the unit with its message: nothing silently replaces it.
    """
    if has_capability(predictor, "search_predict"):
        return np.asarray(predictor.search_predict(X, y, folds, grid, method), float)
    out = np.full((len(grid), len(X)), np.nan)
    for g, params in enumerate(grid):
        for train, test in folds:
            try:
                model = clone(predictor).set_params(**params).fit(X[train], y[train])
                out[g, test] = predict_column(model, X[test], method)
            except Exception:  # noqa: BLE001
                out[g, test] = np.nan
    return out


def inner_scores(oof: np.ndarray, y: np.ndarray, folds, metric: Metric) -> np.ndarray:
    """Mean inner-fold score per grid point (``GridSearchCV``'s ``mean_test_score``)."""
    scores = np.array(
        [
            [metric.fn(y[test], row[test]) if np.isfinite(row[test]).all() else np.nan for _, test in folds]
            for row in oof
        ]
    )
    return scores.mean(axis=1)


def choose(means: np.ndarray, metric: Metric) -> int:
    """GridSearchCV's rule: best mean, first in grid order on a tie; NaN scores rank last."""
    signed = means if metric.greater_is_better else -means
    signed = np.where(np.isnan(signed), -np.inf, signed)
    return int(np.flatnonzero(signed == signed.max())[0])


def select(predictor, X, y, folds, metric: Metric) -> tuple[dict, list[float]]:
    """The chosen grid point and every point's mean inner score (``({}, [])`` without a grid)."""
    grid = declared_grid(predictor)
    if len(grid) == 1 or not folds:
        return grid[0], []
    oof = out_of_fold(predictor, X, y, folds, grid, "predict" if metric.needs == "label" else "predict_proba")
    means = inner_scores(oof, y, folds, metric)
    return grid[choose(means, metric)], means.tolist()
