"""Reference floors: what a task's score is worth, scored like any predictor.

A score means nothing without what a model that does not use the sense being studied can do. The
floors are submitted, evaluated and ranked exactly as the baselines are (entry points in
``graspbench.predictors``, cards with ``kind="floor"``), and each reads only what its name says:

- ``floor-majority`` reads nothing: the training folds' majority class, with their class frequency
  as P(stable). Under balanced accuracy it scores 0.5 whatever the class balance.
- ``floor-joints`` reads only the final joint angles (the hand's closure, which encodes the
  object's size) and, where a recording has it (v4), the closing torque set point, through the
  strongest of several learners, chosen per fold in the inner loop:
  logistic regression, an RBF SVM and a random forest (:class:`ModalityProbe`).
- ``floor-object-grasp`` reads only what is known before anything is sensed: the object's class and
  scale and the grasp strategy (a smoothed stable rate per combination). On a recording balanced
  per object x scale x strategy it has nothing to learn.
- ``probe-touch``, ``probe-touch-joints``, ``probe-pose``: the same learners on the final frame's
  tactile moments, those with the joints, or the object-relative hand pose. With ``floor-joints``
  they say what each single modality carries, with one learner family for all.

Examples
--------
>>> MajorityClass.card.kind, ModalityProbe(modality="joints").modalities()
('floor', {'joints'})
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from graspbench.features import MomentFeatures, PoseFeatures

_AUTHORS = ("graspbench developers",)


class MajorityClass(ClassifierMixin, BaseEstimator):
    """The training folds' majority class; P(stable) is their stable fraction. Reads nothing."""

    card = PredictorCard(
        name="floor-majority",
        version="1.0",
        modalities=(),
        authors=_AUTHORS,
        license="Apache-2.0",
        kind="floor",
        reference="the majority-class floor every benchmark reports",
        description="Predicts the training folds' majority class; P(stable) = their stable fraction. Reads nothing.",
    )

    def fit(self, X, y):
        y = np.asarray(y)
        self.classes_ = np.unique(y)
        self.prior_ = np.array([np.mean(y == c) for c in self.classes_])
        return self

    def predict_proba(self, X):
        check_is_fitted(self, "prior_")
        return np.tile(self.prior_, (len(X), 1))

    def predict(self, X):
        check_is_fitted(self, "prior_")
        return np.full(len(X), self.classes_[np.argmax(self.prior_)])


class ObjectGraspPrior(ClassifierMixin, BaseEstimator):
    """P(stable | object class, scale, strategy) from the training folds, Laplace-smoothed towards
    the overall rate with ``pseudo`` pseudo-counts. Reads the object and the planned grasp only."""

    card = PredictorCard(
        name="floor-object-grasp",
        version="1.0",
        modalities=("object", "grasp"),
        authors=_AUTHORS,
        license="Apache-2.0",
        kind="floor",
        reference="what is known before the grasp is executed (thesis O, G)",
        description="Smoothed stable rate per (object class, scale, strategy) of the training folds; senses nothing.",
    )

    def __init__(self, pseudo=2.0):
        self.pseudo = pseudo

    @staticmethod
    def _keys(X) -> list[tuple]:
        return list(
            zip(
                X.episode_field("object_class").tolist(),
                np.round(X.episode_field("object_scale"), 3).tolist(),
                X.episode_field("strategy").tolist(),
            )
        )

    def fit(self, X, y):
        y = np.asarray(y)
        self.classes_ = np.unique(y)
        self.overall_ = float(np.mean(y == self.classes_[-1]))
        counts: dict[tuple, list[float]] = {}
        for key, label in zip(self._keys(X), y):
            c = counts.setdefault(key, [0.0, 0.0])
            c[0] += label == self.classes_[-1]
            c[1] += 1
        self.rates_ = {k: (s + self.pseudo * self.overall_) / (n + self.pseudo) for k, (s, n) in counts.items()}
        return self

    def predict_proba(self, X):
        check_is_fitted(self, "rates_")
        p = np.array([self.rates_.get(k, self.overall_) for k in self._keys(X)])
        return np.column_stack([1 - p, p]) if len(self.classes_) == 2 else np.ones((len(X), 1))

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


_MODALITIES = {
    "joints": ({"joints"}, "the final joint angles"),
    "tactile": ({"tactile"}, "the final frame's tactile moments"),
    "tactile+joints": ({"tactile", "joints"}, "the final frame's tactile moments and joint angles"),
    "pose": ({"pose"}, "the object-relative hand pose and approach angle"),
}


def _learner(name: str, random_state: int):
    if name == "logistic":
        return make_pipeline(StandardScaler(), LogisticRegression(max_iter=2000))
    if name == "svm":
        return make_pipeline(StandardScaler(), SVC(C=1.0, gamma="scale", random_state=random_state))
    if name == "forest":
        return RandomForestClassifier(n_estimators=100, min_samples_leaf=2, random_state=random_state, n_jobs=1)
    raise ValueError(f"learner {name!r}: expected logistic, svm or forest")


class ModalityProbe(ClassifierMixin, BaseEstimator):
    """The strongest of several learners on one modality's features (the inner loop picks the learner).

    Parameters
    ----------
    modality : {"joints", "tactile", "tactile+joints", "pose"}
        What it reads (see ``_MODALITIES``); ``joints`` is the no-touch floor.
    learner : {"logistic", "svm", "forest"}
        The learner; ``param_grid`` lets the harness choose it in every fold's inner loop.
    """

    card = PredictorCard(
        name="probe",
        version="1.0",
        modalities=("tactile", "joints", "pose"),
        authors=_AUTHORS,
        license="Apache-2.0",
        kind="probe",
        capabilities=("modalities",),
        options={"modality": tuple(_MODALITIES)},
        reference="a single-modality probe: logistic regression, an RBF SVM or a random forest, chosen per fold",
        description="The best of three learners, chosen in the inner loop, on one modality's final-frame features.",
        budget={"rdcv": 10, "holdout": 10, "learning_curve": 5},
    )
    param_grid = {"learner": ["logistic", "svm", "forest"]}

    def __init__(self, modality="joints", learner="logistic", random_state=0):
        self.modality = modality
        self.learner = learner
        self.random_state = random_state

    def modalities(self) -> set[str]:
        return set(_MODALITIES[self.modality][0])

    def _features(self, X) -> np.ndarray:
        if self.modality == "pose":
            return PoseFeatures().transform(X)
        if self.modality == "tactile":
            return MomentFeatures(joints=False).transform(X)
        F = (
            X.final_frame("observation.state").astype(float)
            if self.modality == "joints"
            else MomentFeatures(joints=True).transform(X)
        )
        # What the robot commanded is known before anything is sensed: a v4 recording's closing torque
        # set point goes with the joints, so that touch has to beat what the robot already knows.
        if "grip_torque" in getattr(X, "optional_fields", ()):
            F = np.column_stack([F, X.episode_field("grip_torque").astype(float)])
        return F

    def fit(self, X, y):
        self.model_ = _learner(self.learner, self.random_state).fit(self._features(X), np.asarray(y))
        self.classes_ = self.model_.classes_
        return self

    def _scores(self, X) -> np.ndarray:
        F = self._features(X)
        if self.learner == "svm":  # no Platt folds: a logistic squash of the margin is P(stable)'s ranking
            d = self.model_.decision_function(F)
            p = 1 / (1 + np.exp(-d))
            return np.column_stack([1 - p, p])
        return self.model_.predict_proba(F)

    def predict_proba(self, X):
        check_is_fitted(self, "model_")
        return self._scores(X)

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


_PROBE = dict(
    authors=_AUTHORS,
    license="Apache-2.0",
    capabilities=("modalities",),
    reference="a single-modality probe: logistic regression, an RBF SVM or a random forest, chosen per fold",
    budget={"rdcv": 10, "holdout": 10, "learning_curve": 5},
)


def _card(name: str, modality: str, kind: str) -> PredictorCard:
    what = _MODALITIES[modality][1]
    return PredictorCard(
        name=name,
        version="1.0",
        modalities=tuple(sorted(_MODALITIES[modality][0])),
        kind=kind,
        description=f"The best of logistic regression, an RBF SVM and a random forest, chosen in "
        f"the inner loop, on {what}.",
        **_PROBE,
    )


class JointsFloor(ModalityProbe):
    """``floor-joints``: the strongest no-touch model, on the final joint angles alone."""

    card = _card("floor-joints", "joints", "floor")

    def __init__(self, learner="logistic", random_state=0):
        super().__init__(modality="joints", learner=learner, random_state=random_state)


class TouchProbe(ModalityProbe):
    """``probe-touch``: the same learners on the final frame's tactile moments alone."""

    card = _card("probe-touch", "tactile", "probe")

    def __init__(self, learner="logistic", random_state=0):
        super().__init__(modality="tactile", learner=learner, random_state=random_state)


class TouchJointsProbe(ModalityProbe):
    """``probe-touch-joints``: the same learners on tactile moments and joint angles."""

    card = _card("probe-touch-joints", "tactile+joints", "probe")

    def __init__(self, learner="logistic", random_state=0):
        super().__init__(modality="tactile+joints", learner=learner, random_state=random_state)


class PoseProbe(ModalityProbe):
    """``probe-pose``: the same learners on the object-relative hand pose alone."""

    card = _card("probe-pose", "pose", "probe")

    def __init__(self, learner="logistic", random_state=0):
        super().__init__(modality="pose", learner=learner, random_state=random_state)
