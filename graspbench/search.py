"""The inner loop: choose a predictor's hyperparameters on training episodes alone.

A predictor declares its grid as a class attribute ``param_grid`` (a dict of lists, or a list of
them, as ``GridSearchCV`` takes it). The choice is GridSearchCV's: the grid point with the best
mean inner-fold score of the task's main metric, the first in grid order on a tie, so the
harness and ``GridSearchCV(..., scoring=<the same metric>)`` agree point for point.

A predictor may also offer a faster way to the same numbers, a public method

    search_predict(X, y, folds, grid, method) -> ndarray of shape (len(grid), len(X))

returning, for every grid point, the out-of-fold ``predict`` labels (``method="predict"``) or
P(stable) (``method="predict_proba"``) over the inner ``folds``. It must equal fitting a clone
per grid point and fold; it exists so that work that does not depend on the swept parameter (a
Gram matrix across regularisation values) is done once. ``check_search_predict`` tests exactly
that equality.

Examples
--------
>>> from sklearn.model_selection import ParameterGrid
>>> grid_points({"C": [1, 10], "gamma": [0.1]})
[{'C': 1, 'gamma': 0.1}, {'C': 10, 'gamma': 0.1}]
"""

from __future__ import annotations

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import ParameterGrid

from graspbench.metrics import Metric


def grid_points(param_grid) -> list[dict]:
    return list(ParameterGrid(param_grid)) if param_grid else [{}]


def declared_grid(predictor) -> list[dict]:
    """The grid points of ``predictor.param_grid`` (``[{}]`` when it declares none)."""
    return grid_points(getattr(predictor, "param_grid", None))


def out_of_fold(predictor, X, y, folds, grid: list[dict], method: str) -> np.ndarray:
    """``(len(grid), len(X))`` out-of-fold predictions; the predictor's ``search_predict`` if it has one.

    As ``GridSearchCV(error_score=np.nan)``: a grid point whose fit or prediction raises on an inner
    fold gets NaN there (and so ranks last) instead of failing the whole unit. When the shared
    ``search_predict`` raises, the points are fitted one by one so that only the failing ones are lost.
    """
    hook = getattr(predictor, "search_predict", None)
    if hook is not None:
        try:
            return np.asarray(hook(X, y, folds, grid, method), float)
        except Exception:  # noqa: BLE001 - one bad grid point must not sink the others
            pass
    out = np.full((len(grid), len(X)), np.nan)
    for g, params in enumerate(grid):
        for train, test in folds:
            try:
                model = clone(predictor).set_params(**params).fit(X[train], y[train])
                out[g, test] = predict(model, X[test], method)
            except Exception:  # noqa: BLE001
                out[g, test] = np.nan
    return out


def predict(model, X, method: str) -> np.ndarray:
    """Labels, or the P(stable) column of ``predict_proba`` (found through ``classes_``)."""
    if method == "predict":
        return np.asarray(model.predict(X))
    proba = np.asarray(model.predict_proba(X), float)
    return proba[:, list(model.classes_).index(1)]


def inner_scores(oof: np.ndarray, y: np.ndarray, folds, metric: Metric) -> np.ndarray:
    """Mean inner-fold score per grid point (``GridSearchCV``'s ``mean_test_score``)."""
    scores = np.array([[metric.fn(y[test], row[test]) if np.isfinite(row[test]).all() else np.nan
                        for _, test in folds] for row in oof])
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


def check_search_predict(predictor, X, y, folds, grid: list[dict], method: str) -> float:
    """Largest difference between ``search_predict`` and fitting a clone per grid point and fold."""
    fast = np.asarray(predictor.search_predict(X, y, folds, grid, method), float)
    slow = np.full_like(fast, np.nan)
    for g, params in enumerate(grid):
        for train, test in folds:
            slow[g, test] = predict(clone(predictor).set_params(**params).fit(X[train], y[train]), X[test], method)
    return float(np.nanmax(np.abs(fast - slow)))
