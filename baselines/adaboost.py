"""AdaBoost on decision stumps over final-frame moments and joints (thesis 3.1.1, 3.3.2).

The thesis ran 200 rounds with a branching factor of 1 (stumps) on image moments plus joints.

Examples
--------
>>> from baselines.adaboost import AdaBoostStability
>>> AdaBoostStability().get_params()["n_estimators"]
200
"""

from __future__ import annotations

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
        name="adaboost", version="1.0", modalities=("tactile", "joints"), authors=("graspbench developers",),
        license="Apache-2.0", reference=THESIS,
        description="AdaBoost (SAMME) on decision stumps, final-frame tactile moments and joint angles.",
    )

    def __init__(self, n_estimators=200, learning_rate=1.0, joints=True, random_state=0):
        self.n_estimators = n_estimators
        self.learning_rate = learning_rate
        self.joints = joints
        self.random_state = random_state

    def _pipeline(self):
        return make_pipeline(
            MomentFeatures(representation="raw", joints=self.joints),
            StandardScaler(),
            AdaBoostClassifier(DecisionTreeClassifier(max_depth=1), n_estimators=self.n_estimators,
                               learning_rate=self.learning_rate, random_state=self.random_state),
        )
