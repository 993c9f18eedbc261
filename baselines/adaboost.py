"""AdaBoost on decision stumps over final-frame moments and joints (thesis 3.1.1, 3.3.2).

The thesis ran 200 rounds with a branching factor of 1 (stumps) on image moments plus joints.

Examples
--------
>>> from baselines.adaboost import AdaBoostStability
>>> AdaBoostStability().get_params()["n_estimators"]
200
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit
from sklearn.ensemble import AdaBoostClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.tree import DecisionTreeClassifier

from baselines._oneshot import PipelinePredictor
from graspbench import PredictorCard
from graspbench.features import MomentFeatures

THESIS = "Bekiroglu, Learning to Assess Grasp Stability from Vision, Touch and Proprioception, KTH 2012, sec. 3.1.1"


class AdaBoostStability(PipelinePredictor):
    card = PredictorCard(
        name="adaboost",
        kind="baseline",
        version="1.0",
        modalities=("tactile", "joints"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference=THESIS,
        description="AdaBoost (SAMME) on decision stumps, final-frame tactile moments and joint angles.",
        capabilities=("modalities",),
        options={"joints": (True, False)},
        # Measured on 2 cores: 0.5-1 s per fit; scored on the first repeats of the tasks' splits by default.
        budget={"rdcv": 10, "holdout": 10, "learning_curve": 5},
    )

    def __init__(self, n_estimators=200, learning_rate=1.0, joints=True, random_state=0):
        self.n_estimators = n_estimators
        self.learning_rate = learning_rate
        self.joints = joints
        self.random_state = random_state

    def fit(self, X, y):
        super().fit(X, y)
        self.stumps_ = _compile(self.pipeline_)
        return self

    def predict_proba(self, X):
        """Same numbers as the fitted scikit-learn pipeline, computed with one vectorised pass.

        scikit-learn evaluates the 200 stumps one estimator call at a time (tens of milliseconds per
        grasp); the compiled form keeps the per-grasp latency well under a millisecond.
        """
        if not hasattr(self, "stumps_"):
            return super().predict_proba(X)  # raises NotFittedError
        features, mean, scale, feature, threshold, sign, weight = self.stumps_
        z = ((features.transform(X) - mean) / scale).astype(np.float32)  # trees compare in float32
        votes = np.where(z[:, feature] <= threshold, sign[0], sign[1])
        p = expit(2 * (votes @ weight))
        return np.column_stack([1 - p, p])

    def _pipeline(self):
        return make_pipeline(
            MomentFeatures(representation="raw", joints=self.joints),
            StandardScaler(),
            AdaBoostClassifier(
                DecisionTreeClassifier(max_depth=1),
                n_estimators=self.n_estimators,
                learning_rate=self.learning_rate,
                random_state=self.random_state,
            ),
        )


def _compile(pipeline):
    """Pull the scaler and the stumps out of a fitted pipeline into arrays (two classes, SAMME)."""
    features, scaler, boost = (step for _, step in pipeline.steps)
    classes = boost.classes_
    feature, threshold, sign_left, sign_right = [], [], [], []
    for est in boost.estimators_:
        tree = est.tree_

        def to_sign(node, est=est, tree=tree):
            return 1.0 if est.classes_[np.argmax(tree.value[node])] == classes[1] else -1.0

        if tree.node_count == 1:  # a stump that never split votes one way
            feature.append(0), threshold.append(np.inf), sign_left.append(to_sign(0)), sign_right.append(to_sign(0))
        else:
            feature.append(tree.feature[0]), threshold.append(tree.threshold[0])
            sign_left.append(to_sign(tree.children_left[0])), sign_right.append(to_sign(tree.children_right[0]))
    weight = boost.estimator_weights_[: len(boost.estimators_)]
    scale = np.where(scaler.scale_ is None, 1.0, scaler.scale_)
    return (
        features,
        scaler.mean_,
        scale,
        np.array(feature),
        np.array(threshold),
        (np.array(sign_left), np.array(sign_right)),
        weight / weight.sum(),
    )
