"""Predictors for the harness tests: a spy, a memoriser, and ones that fail on chosen folds."""

import os
import time

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin

from graspbench import PredictorCard
from tests.sklearn_compat import logistic


class Pressure(ClassifierMixin, BaseEstimator):
    """Logistic regression on total pressure per pad; a grid over C."""

    card = PredictorCard(name="pressure", version="1", modalities=("tactile",))
    param_grid = {"C": [0.01, 1.0, 100.0]}

    def __init__(self, C=1.0):
        self.C = C

    def _x(self, X):
        return np.column_stack([v.sum(axis=(1, 2)) for v in X.tactile().values()])

    def fit(self, X, y):
        self.model_ = logistic(self.C, max_iter=2000).fit(self._x(X), y)
        self.classes_ = self.model_.classes_
        return self

    def predict_proba(self, X):
        return self.model_.predict_proba(self._x(X))

    def predict(self, X):
        return self.classes_[self.predict_proba(X).argmax(axis=1)]


class Spy(Pressure):
    """Writes every episode set it is fitted or asked about to ``$SPY_LOG`` (one line per call)."""

    card = PredictorCard(name="spy", version="1", modalities=("tactile",))

    def _log(self, what, X):
        with open(os.environ["SPY_LOG"], "a") as f:
            f.write(what + " " + ",".join(map(str, X.episode_index.tolist())) + "\n")

    def fit(self, X, y):
        self._log("fit", X)
        return super().fit(X, y)

    def predict_proba(self, X):
        self._log("predict", X)
        return super().predict_proba(X)


class Memoriser(ClassifierMixin, BaseEstimator):
    """Remembers each training episode's label; knows nothing about any other episode."""

    card = PredictorCard(name="memoriser", version="1", modalities=("tactile",))

    def fit(self, X, y):
        self.seen_ = dict(zip(X.episode_index.tolist(), np.asarray(y).tolist()))
        self.classes_ = np.array([0, 1])
        return self

    def predict_proba(self, X):
        rng = np.random.default_rng(0)
        p = np.array([self.seen_.get(e, rng.uniform()) for e in X.episode_index.tolist()], float)
        return np.column_stack([1 - p, p])

    def predict(self, X):
        return (self.predict_proba(X)[:, 1] > 0.5).astype(int)


class FailsOn(Pressure):
    """Misbehaves when its training set holds episode ``episode`` (so only on some folds)."""

    card = PredictorCard(name="fails-on", version="1", modalities=("tactile",))
    param_grid = None

    def __init__(self, how="raise", episode=0, C=1.0):
        self.how = how
        self.episode = episode
        self.C = C

    def fit(self, X, y):
        super().fit(X, y)
        self.bad_ = self.episode not in X.episode_index
        if self.bad_ and self.how == "raise":
            raise RuntimeError(f"deliberate failure without episode {self.episode}")
        if self.bad_ and self.how == "sleep":
            time.sleep(30)
        if self.bad_ and self.how == "memory":
            self.ballast_ = np.ones(400_000_000 // 8)  # 400 MB, touched
        return self

    def predict_proba(self, X):
        p = super().predict_proba(X)
        if self.bad_ and self.how == "nan":
            p[0] = np.nan
        if self.bad_ and self.how == "not-proba":
            p = p * 2
        return p


class Interrupts(Pressure):
    """Stops the whole run (like Ctrl-C) at its ``stop_after``-th fit in this process, if ``$STOP`` is set."""

    card = PredictorCard(name="interrupts", version="1", modalities=("tactile",))
    param_grid = None
    fits = 0

    def fit(self, X, y):
        type(self).fits += 1
        if os.environ.get("STOP") and type(self).fits > 3:
            raise KeyboardInterrupt
        return super().fit(X, y)


class FailsForLargeC(Pressure):
    """Raises whenever C > 10: the inner loop must skip those grid points, not fail the fold."""

    card = PredictorCard(name="fails-large-c", version="1", modalities=("tactile",))

    def fit(self, X, y):
        if self.C > 10:
            raise ValueError("C too large for this predictor")
        return super().fit(X, y)


class PartiallyObserving(Pressure):
    """Pressure and joints on full observation; the joints alone (its partial model) when shown less."""

    card = PredictorCard(
        name="partially-observing",
        version="1",
        modalities=("tactile", "joints"),
        capabilities=("predict_proba_partial",),
    )
    param_grid = {}

    def _x(self, X):
        return np.column_stack([super()._x(X), X.final_frame("observation.state")])

    def fit(self, X, y):
        super().fit(X, y)
        self.joints_only_ = logistic(max_iter=2000).fit(X.final_frame("observation.state"), y)
        return self

    def predict_proba_partial(self, X):
        assert "tactile" not in X.modalities, "the harness showed touch to a partial-observation query"
        return self.joints_only_.predict_proba(X.final_frame("observation.state"))
