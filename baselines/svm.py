"""RBF SVM with Platt-scaled probabilities over final-frame moments and joints (thesis 3.1.1).

Thesis defaults gamma = 0.03, C = 0.4; ``param_grid`` is the 5 x 5 grid the harness's inner loop
searches (outside the harness: ``GridSearchCV(SVMStability(), SVMStability.param_grid)``).
The SVM is libSVM's (``SVC``) on a precomputed RBF Gram matrix of the standardised
features, with Platt's sigmoid fitted on held-out folds of the training episodes
(``CalibratedClassifierCV(method="sigmoid", ensemble=False)``, which scikit-learn 1.9 recommends
over ``SVC(probability=True)``). As in libSVM and ``SVC(probability=True)``, ``predict`` is the
sign of the SVM decision, not the argmax of the Platt probabilities (they can disagree right at
the boundary).

The Gram matrix is precomputed (with ``cdist``, exact per pair) so that :meth:`search_predict`
can build it once per inner fold and bandwidth and reuse it for every C, and skip the Platt fits
when only labels are scored, while giving exactly the numbers ``fit`` + ``predict`` give.

Examples
--------
>>> from baselines.svm import SVMStability
>>> SVMStability().get_params()["gamma"]
0.03
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist
from scipy.special import expit
from sklearn import config_context
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.model_selection import StratifiedKFold
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from graspbench.features import MomentFeatures


class SVMStability(ClassifierMixin, BaseEstimator):
    card = PredictorCard(
        name="svm",
        kind="baseline",
        version="1.1",
        modalities=("tactile", "joints"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference="Bekiroglu 2012, sec. 3.1.1 (libSVM, RBF, Platt probabilities)",
        description="RBF SVC (gamma 0.03, C 0.4 by default) with Platt scaling on final-frame moments and joints.",
        capabilities=("modalities", "search_predict"),
        options={"joints": (True, False)},
        # The 25-point grid on every unit: scored on the first repeats of the tasks' splits by default.
        budget={"rdcv": 50, "holdout": 10, "learning_curve": 10},
    )
    param_grid = {"gamma": [0.003, 0.01, 0.03, 0.1, 0.3], "C": [0.1, 0.4, 1.0, 4.0, 10.0]}

    def __init__(self, gamma=0.03, C=0.4, joints=True, representation="raw", units="texel", random_state=0):
        self.gamma = gamma
        self.C = C
        self.joints = joints
        self.representation = representation  # "raw" moments (chapter 3) or normalised "central" ones (chapter 4)
        self.units = units  # "texel" (the thesis) or "metric" (mm and N: the same on pads of another pitch)
        self.random_state = random_state

    def modalities(self) -> set[str]:
        return MomentFeatures(joints=self.joints).modalities()

    def _features(self, X):
        return MomentFeatures(representation=self.representation, joints=self.joints, units=self.units).transform(X)

    def _calibrated(self, C):
        # Platt scaling (thesis 3.1.1, [85]): a sigmoid on the SVM output fitted on held-out folds.
        return CalibratedClassifierCV(
            SVC(kernel="precomputed", C=C),
            method="sigmoid",
            ensemble=False,
            cv=StratifiedKFold(3, shuffle=True, random_state=self.random_state),
        )

    def fit(self, X, y):
        y = np.asarray(y)
        F = self._features(X)
        self.scaler_ = StandardScaler().fit(F)
        Z = self.scaler_.transform(F)
        self.calibrated_ = self._calibrated(self.C).fit(_gram(Z, Z, self.gamma), y)
        self.classes_ = self.calibrated_.classes_
        self.gamma_ = self.gamma
        self._compile(Z)
        return self

    def _compile(self, Z):
        (inner,) = self.calibrated_.calibrated_classifiers_  # ensemble=False: one SVC on all training episodes
        svc, (sigmoid,) = inner.estimator, inner.calibrators
        self.support_vectors_ = Z[svc.support_]
        self.dual_ = svc.dual_coef_[0].copy()
        self.intercept_ = float(svc.intercept_[0])
        self.platt_ = (float(sigmoid.a_), float(sigmoid.b_))

    def decision_function(self, X):
        """The SVM output: sum_i alpha_i y_i K(x, x_i) + b over the support vectors."""
        check_is_fitted(self, "support_vectors_")
        Z = (self._features(X) - self.scaler_.mean_) / self.scaler_.scale_
        return _gram(Z, self.support_vectors_, self.gamma_) @ self.dual_ + self.intercept_

    def predict_proba(self, X):
        a, b = self.platt_
        p = expit(-(a * self.decision_function(X) + b))
        return np.column_stack([1 - p, p])

    def predict(self, X):
        return self.classes_[(self.decision_function(X) > 0).astype(int)]

    def search_predict(self, X, y, folds, grid, method):
        """Out-of-fold predictions for every grid point (see :mod:`graspbench.harness.search`).

        Per inner fold: features standardised once, squared distances once, the Gram matrix once
        per gamma and shared by every C; labels need one SVC fit per point (no Platt folds).
        """
        y = np.asarray(y)
        F = self._features(X)
        out = np.full((len(grid), len(X)), np.nan)
        # Per-call parameter validation and finiteness checks (the inputs are finite Gram matrices
        # built here) would otherwise be most of the time of these small fits.
        with config_context(assume_finite=True, skip_parameter_validation=True):
            for train, test in folds:
                self._search_fold(F, y, train, test, grid, method, out)
        return out

    def _search_fold(self, F, y, train, test, grid, method, out):
        scaler = StandardScaler().fit(F[train])
        Zt, Zs = scaler.transform(F[train]), scaler.transform(F[test])
        d_tt, d_st = cdist(Zt, Zt, "sqeuclidean"), cdist(Zs, Zt, "sqeuclidean")
        for gamma in dict.fromkeys(g.get("gamma", self.gamma) for g in grid):
            K_tt, K_st = np.exp(-gamma * d_tt), np.exp(-gamma * d_st)
            for i, g in enumerate(grid):
                if g.get("gamma", self.gamma) != gamma:
                    continue
                C = g.get("C", self.C)
                if method == "predict":
                    svc = SVC(kernel="precomputed", C=C).fit(K_tt, y[train])
                    d = K_st[:, svc.support_] @ svc.dual_coef_[0] + svc.intercept_[0]
                    out[i, test] = svc.classes_[(d > 0).astype(int)]
                else:
                    cal = self._calibrated(C).fit(K_tt, y[train])
                    (inner,) = cal.calibrated_classifiers_
                    svc, (sigmoid,) = inner.estimator, inner.calibrators
                    d = K_st[:, svc.support_] @ svc.dual_coef_[0] + svc.intercept_[0]
                    out[i, test] = expit(-(sigmoid.a_ * d + sigmoid.b_))


def _gram(A, B, gamma):
    # cdist computes each pair on its own, so a sub-matrix equals the Gram matrix of the subset exactly.
    return np.exp(-gamma * cdist(A, B, "sqeuclidean"))
