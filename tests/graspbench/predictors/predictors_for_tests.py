"""Predictors that break the contract in one way each, and one that keeps it (for check/registry tests)."""

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from tests.sklearn_compat import logistic


class Good(ClassifierMixin, BaseEstimator):
    card = PredictorCard(name="test-good", version="1", modalities=("tactile", "joints"))

    def __init__(self, C=1.0):
        self.C = C

    def _x(self, X):
        pressure = [v.sum(axis=(1, 2)) for v in X.tactile().values()]
        return np.column_stack(pressure + [X.final_frame("observation.state")])

    def fit(self, X, y):
        self.model_ = logistic(self.C, max_iter=1000).fit(self._x(X), y)
        self.classes_ = self.model_.classes_
        return self

    def predict_proba(self, X):
        check_is_fitted(self)
        return self.model_.predict_proba(self._x(X))

    def predict(self, X):
        return self.classes_[self.predict_proba(X).argmax(axis=1)]


class RowsDontSum(Good):
    card = PredictorCard(name="test-rows", version="1", modalities=("tactile", "joints"))

    def predict_proba(self, X):
        return super().predict_proba(X) * 0.9


class LogicInInit(Good):
    card = PredictorCard(name="test-init", version="1", modalities=("tactile", "joints"))

    def __init__(self, C=1.0):
        self.C = float(C) * 2  # changes its parameter: breaks clone


class FitReturnsNone(Good):
    card = PredictorCard(name="test-fit", version="1", modalities=("tactile", "joints"))

    def fit(self, X, y):
        super().fit(X, y)
        return None


class ReadsPoseUndeclared(Good):
    card = PredictorCard(name="test-modality", version="1", modalities=("tactile", "joints"))

    def _x(self, X):
        return np.column_stack([super()._x(X), X.final_frame("observation.object_pose")])


class BatchNormalises(Good):
    """Standardises with the test batch's own statistics: a leak check_predictor must catch."""

    card = PredictorCard(name="test-batch", version="1", modalities=("tactile", "joints"))

    def _x(self, X):
        x = super()._x(X)
        return (x - x.mean(axis=0)) / (x.std(axis=0) + 1e-9)


class WrongClasses(Good):
    card = PredictorCard(name="test-classes", version="1", modalities=("tactile", "joints"))

    def fit(self, X, y):
        super().fit(X, y)
        self.classes_ = np.array(["unstable", "stable"])
        return self


class NoCard(ClassifierMixin, BaseEstimator):
    def fit(self, X, y):
        return self

    def predict_proba(self, X):
        return np.full((len(X), 2), 0.5)

    def predict(self, X):
        return np.zeros(len(X), int)


class UnknownModality(Good):
    card = PredictorCard(
        name="test-unknown-modality", version="1", modalities=("tactile", "joints"), capabilities=("modalities",)
    )

    def modalities(self):
        return {"tactile", "smell"}


class UndeclaredHook(Good):
    """Offers search_predict without declaring it: the harness would never call it."""

    card = PredictorCard(name="test-undeclared", version="1", modalities=("tactile", "joints"))

    def search_predict(self, X, y, folds, grid, method):
        raise AssertionError("never called")


class PredictsUnfitted(Good):
    card = PredictorCard(name="test-unfitted", version="1", modalities=("tactile", "joints"))

    def predict_proba(self, X):
        return np.full((len(X), 2), 0.5)


class ProbaRaises(Good):
    card = PredictorCard(name="test-proba-raises", version="1", modalities=("tactile", "joints"))

    def predict_proba(self, X):
        check_is_fitted(self)
        raise RuntimeError("no probabilities today")


class ThreeColumns(Good):
    card = PredictorCard(name="test-three-columns", version="1", modalities=("tactile", "joints"))

    def predict_proba(self, X):
        p = super().predict_proba(X)
        return np.column_stack([p, np.zeros(len(p))])


class NegativeProba(Good):
    card = PredictorCard(name="test-negative", version="1", modalities=("tactile", "joints"))

    def predict_proba(self, X):
        p = super().predict_proba(X)
        return np.column_stack([p[:, 0] + 1.5, p[:, 1] - 1.5])


class LabelsOutsideClasses(Good):
    card = PredictorCard(name="test-labels", version="1", modalities=("tactile", "joints"))

    def predict(self, X):
        return np.full(len(X), 7)


class Unpicklable(Good):
    card = PredictorCard(name="test-unpicklable", version="1", modalities=("tactile", "joints"))

    def fit(self, X, y):
        super().fit(X, y)
        self.hook_ = lambda x: x  # a lambda does not pickle
        return self


class WrongSearch(Good):
    """A search_predict that is not the same as fitting each grid point."""

    card = PredictorCard(
        name="test-wrong-search", version="1", modalities=("tactile", "joints"), capabilities=("search_predict",)
    )
    param_grid = {"C": [0.1, 10.0]}

    def search_predict(self, X, y, folds, grid, method):
        return np.full((len(grid), len(X)), 0.5)


class PeeksInPartial(Good):
    """Its partial-observation answer reads touch, which is not known before the grasp is executed."""

    card = PredictorCard(
        name="test-peeks",
        version="1",
        modalities=("tactile", "joints", "object"),
        capabilities=("predict_proba_partial",),
    )

    def predict_proba_partial(self, X):
        return self.predict_proba(X)
