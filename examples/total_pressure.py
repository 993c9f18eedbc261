"""A minimal graspbench submission: logistic regression on per-pad total pressure and joint angles.

Copy this file to start your own predictor; check it with
``graspbench check examples/total_pressure.py:TotalPressure``.
"""

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard


class TotalPressure(ClassifierMixin, BaseEstimator):
    card = PredictorCard(
        name="example-total-pressure",
        version="1.0",
        modalities=("tactile", "joints"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        description="Logistic regression on the final frame's total pressure per pad and joint angles.",
    )

    def __init__(self, class_weight=None):
        self.class_weight = class_weight  # "balanced" weighs the rarer outcome up

    def _features(self, X):
        pressure = [v.sum(axis=(1, 2)) for v in X.tactile(final=True).values()]
        return np.column_stack(pressure + [X.final_frame("observation.state")])

    def fit(self, X, y):
        self.model_ = make_pipeline(StandardScaler(), LogisticRegression(class_weight=self.class_weight)).fit(
            self._features(X), y
        )
        self.classes_ = self.model_.classes_
        return self

    def predict_proba(self, X):
        check_is_fitted(self)
        return self.model_.predict_proba(self._features(X))

    def predict(self, X):
        return self.classes_[self.predict_proba(X).argmax(axis=1)]
