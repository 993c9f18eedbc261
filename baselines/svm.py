"""RBF SVM with Platt-scaled probabilities over final-frame moments and joints (thesis 3.1.1).

Thesis defaults gamma = 0.03, C = 0.4. With ``grid=True`` both are chosen in an inner loop
(``GridSearchCV``, stratified 3-fold on the training episodes only).

Examples
--------
>>> from baselines.svm import SVMStability
>>> SVMStability().get_params()["gamma"]
0.03
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit
from sklearn.calibration import CalibratedClassifierCV
from sklearn.model_selection import GridSearchCV, StratifiedKFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from baselines._oneshot import PipelinePredictor
from graspbench import PredictorCard
from graspbench.features import MomentFeatures

GRID = {"calibratedclassifiercv__estimator__gamma": [0.003, 0.01, 0.03, 0.1, 0.3],
        "calibratedclassifiercv__estimator__C": [0.1, 0.4, 1.0, 4.0, 10.0]}


class SVMStability(PipelinePredictor):
    card = PredictorCard(
        name="svm", version="1.0", modalities=("tactile", "joints"), authors=("graspbench developers",),
        license="Apache-2.0", reference="Bekiroglu 2012, sec. 3.1.1 (libSVM, RBF, Platt probabilities)",
        description="RBF SVC (gamma 0.03, C 0.4 by default) with Platt scaling on final-frame moments and joints.",
    )

    def __init__(self, gamma=0.03, C=0.4, grid=False, joints=True, random_state=0):
        self.gamma = gamma
        self.C = C
        self.grid = grid
        self.joints = joints
        self.random_state = random_state

    def fit(self, X, y):
        super().fit(X, y)
        self.compiled_ = _compile(self.pipeline_)
        return self

    def predict_proba(self, X):
        """Same numbers as the fitted scikit-learn pipeline, without its per-call input validation.

        scikit-learn re-validates the input at every step (scaler, calibrator, SVC): about 2 ms per
        grasp; the compiled RBF expansion plus the Platt sigmoid is a few tens of microseconds.
        """
        if not hasattr(self, "compiled_"):
            return super().predict_proba(X)  # raises NotFittedError
        features, mean, scale, support, dual, intercept, gamma, a, b = self.compiled_
        z = (features.transform(X) - mean) / scale
        d2 = (z**2).sum(1)[:, None] + (support**2).sum(1)[None, :] - 2 * z @ support.T
        decision = np.exp(-gamma * np.maximum(d2, 0)) @ dual + intercept
        p = expit(-(a * decision + b))
        return np.column_stack([1 - p, p])

    def _pipeline(self):
        pipe = make_pipeline(
            MomentFeatures(representation="raw", joints=self.joints),
            StandardScaler(),
            # Platt scaling (thesis 3.1.1, [85]): a sigmoid on the SVM output fitted on held-out folds of
            # the training episodes; scikit-learn 1.9 deprecates SVC(probability=True) for exactly this.
            CalibratedClassifierCV(SVC(kernel="rbf", gamma=self.gamma, C=self.C), method="sigmoid",
                                   ensemble=False, cv=StratifiedKFold(3, shuffle=True, random_state=self.random_state)),
        )
        if not self.grid:
            return pipe
        return GridSearchCV(pipe, GRID, cv=StratifiedKFold(3, shuffle=True, random_state=self.random_state),
                            scoring="neg_log_loss")

    def modalities(self) -> set[str]:
        return MomentFeatures(joints=self.joints).modalities()


def _compile(fitted):
    """Scaler, support vectors and Platt sigmoid of a fitted pipeline (or of a grid search's best)."""
    pipeline = getattr(fitted, "best_estimator_", fitted)
    features, scaler, calibrated = (step for _, step in pipeline.steps)
    (inner,) = calibrated.calibrated_classifiers_  # ensemble=False: one SVC fitted on all training episodes
    svc, (sigmoid,) = inner.estimator, inner.calibrators
    return (features, scaler.mean_, scaler.scale_, svc.support_vectors_, svc.dual_coef_[0], svc.intercept_[0],
            svc._gamma, sigmoid.a_, sigmoid.b_)
