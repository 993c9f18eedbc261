"""What the one-shot baselines share: a scikit-learn pipeline from episodes to probabilities."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted


class PipelinePredictor(ClassifierMixin, BaseEstimator):
    """Fits ``self._pipeline()`` on episodes; subclasses build the pipeline from their parameters."""

    def _pipeline(self):  # pragma: no cover - every subclass defines it
        raise TypeError(f"{type(self).__name__} must define _pipeline()")

    def fit(self, X, y):
        self.pipeline_ = self._pipeline().fit(X, np.asarray(y))
        self.classes_ = self.pipeline_.classes_
        return self

    def predict_proba(self, X):
        check_is_fitted(self, "pipeline_")
        return self.pipeline_.predict_proba(X)

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def modalities(self) -> set[str]:
        return self._pipeline().steps[0][1].modalities()
