"""The two-HMM classifier of thesis 3.1.2: one HMM for stable, one for unstable moment sequences.

Each class gets a ``hmmlearn.hmm.GMMHMM`` with diagonal-covariance Gaussian-mixture emissions,
trained by Baum-Welch (tolerance 1e-4, at most 10 iterations, thesis 3.3.2) on the moment and
joint sequences, after standardisation and PCA to 95% variance applied to moments and joints
separately (fitted on training episodes only). Topologies:

- ``"ergodic"``: fully connected; emissions initialised by k-means over all frames;
- ``"left-right"``: each state may stay or move to the next; every training sequence is split into
  ``n_states`` equal temporal segments and state k's mixture is fitted on the k-th segments.

The score is the log-likelihood ratio log p(O | stable) - log p(O | unstable) plus the log prior
ratio (equal priors by default); ``predict_proba`` maps the per-frame ratio through a logistic
calibration fitted on the training sequences (Platt scaling; in-sample, hence optimistic on small
sets). ``param_grid`` (numbers of states and mixtures) is what the harness's inner loop searches;
:meth:`HMMStability.search_predict` fits the scaler and PCA once per inner fold for all of it.
"""

from __future__ import annotations

import logging

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import LogisticRegression
from sklearn.mixture import GaussianMixture
from sklearn.utils.validation import check_is_fitted

from graspbench import PredictorCard
from graspbench.features import MomentFeatures, SequencePCA, SequenceScaler


class _DropWeightlessComponentNotice(logging.Filter):
    """hmmlearn logs "Degenerate mixture covariance" on every score() once a mixture component's
    variance is zero in some dimension: a weightless padding component (fewer frames in a segment
    than mixtures, see _left_right_hmm) or a feature constant within a state. The likelihood stays
    finite (the component carries no weight, or the floor applies); the notice floods Dask logs."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.getMessage() != "Degenerate mixture covariance"


logging.getLogger("hmmlearn.hmm").addFilter(_DropWeightlessComponentNotice())


def _left_right_hmm(sequences, n_states, n_mix, random_state, n_iter, tol):
    from hmmlearn.hmm import GMMHMM

    d = sequences[0].shape[1]
    model = GMMHMM(
        n_components=n_states,
        n_mix=n_mix,
        covariance_type="diag",
        n_iter=n_iter,
        tol=tol,
        random_state=random_state,
        init_params="",
        params="stmcw",
    )
    model.startprob_ = np.eye(n_states)[0]
    trans = np.zeros((n_states, n_states))
    for k in range(n_states):
        trans[k, k] = 0.5 if k < n_states - 1 else 1.0
        if k < n_states - 1:
            trans[k, k + 1] = 0.5
    model.transmat_ = trans
    means, covars, weights = np.zeros((n_states, n_mix, d)), np.zeros((n_states, n_mix, d)), np.zeros((n_states, n_mix))
    segments = [[] for _ in range(n_states)]
    for s in sequences:
        for k, part in enumerate(np.array_split(s, n_states)):
            segments[k].append(part if len(part) else s[-1:])
    for k in range(n_states):
        frames = np.concatenate(segments[k])
        # k-means++ seeding without Lloyd iterations: EM refines the mixture anyway, and Baum-Welch after it.
        gmm = GaussianMixture(
            min(n_mix, len(frames)),
            covariance_type="diag",
            random_state=random_state,
            reg_covar=1e-3,
            init_params="k-means++",
        ).fit(frames)
        m = gmm.n_components
        means[k, :m], covars[k, :m], weights[k, :m] = gmm.means_, gmm.covariances_, gmm.weights_
        if m < n_mix:  # too few frames for every component: duplicate the fitted ones, weightless
            means[k, m:], covars[k, m:] = gmm.means_[0], gmm.covariances_[0]
            weights[k, m:] = 1e-6
        weights[k] /= weights[k].sum()
    model.means_, model.covars_, model.weights_ = means, covars + 1e-3, weights
    return model


def _ergodic_hmm(n_states, n_mix, random_state, n_iter, tol):
    from hmmlearn.hmm import GMMHMM

    # hmmlearn initialises GMMHMM means by k-means over all frames: the thesis' ergodic set-up.
    return GMMHMM(
        n_components=n_states,
        n_mix=n_mix,
        covariance_type="diag",
        n_iter=n_iter,
        tol=tol,
        random_state=random_state,
        covars_prior=1e-2,
    )


class TwoHMMClassifier(ClassifierMixin, BaseEstimator):
    """Two-HMM classifier on lists of ``(T_i, d)`` arrays (already featurised)."""

    def __init__(
        self, n_states=3, n_mix=2, topology="left-right", n_iter=10, tol=1e-4, prior_stable=0.5, random_state=0
    ):
        self.n_states = n_states
        self.n_mix = n_mix
        self.topology = topology
        self.n_iter = n_iter
        self.tol = tol
        self.prior_stable = prior_stable
        self.random_state = random_state

    def _hmm(self, sequences):
        if self.topology == "left-right":
            return _left_right_hmm(sequences, self.n_states, self.n_mix, self.random_state, self.n_iter, self.tol)
        if self.topology == "ergodic":
            return _ergodic_hmm(self.n_states, self.n_mix, self.random_state, self.n_iter, self.tol)
        raise ValueError(f"topology {self.topology!r}: expected 'left-right' or 'ergodic'")

    def fit(self, X, y):
        import warnings

        y = np.asarray(y)
        self.classes_ = np.unique(y)
        if len(self.classes_) != 2:
            raise ValueError(f"two-HMM classifier needs two classes, got {self.classes_.tolist()}")
        self.models_ = []
        for c in self.classes_:
            seqs = [s for s, label in zip(X, y) if label == c]
            model = self._hmm(seqs)
            with warnings.catch_warnings():  # hmmlearn warns when 10 iterations end before 1e-4: the thesis' limit
                warnings.simplefilter("ignore")
                model.fit(np.concatenate(seqs), lengths=[len(s) for s in seqs])
            self.models_.append(model)
        llr = self._llr(X)
        self.calibration_ = LogisticRegression().fit(llr[:, None], (y == self.classes_[1]).astype(int))
        return self

    def _llr(self, X) -> np.ndarray:
        """Per-frame log-likelihood ratio of class 1 (stable) over class 0, with the log prior ratio."""
        prior = np.log(self.prior_stable) - np.log(1 - self.prior_stable)
        out = np.empty(len(X))
        for i, s in enumerate(X):
            lo, hi = (m.score(s) for m in self.models_)
            out[i] = (hi - lo) / len(s) + prior / len(s)
        return out

    def decision_function(self, X):
        check_is_fitted(self, "models_")
        return self._llr(X)

    def predict_proba(self, X):
        return self.calibration_.predict_proba(self.decision_function(X)[:, None])

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


class HMMStability(ClassifierMixin, BaseEstimator):
    """The thesis' temporal predictor on episodes: moments + joints sequences -> two HMMs."""

    card = PredictorCard(
        name="hmm",
        kind="baseline",
        version="1.0",
        modalities=("tactile", "joints", "sequence"),
        authors=("graspbench developers",),
        license="Apache-2.0",
        reference="Bekiroglu 2012, sec. 3.1.2 (two HMMs, GMM emissions)",
        description="Stable/unstable GMMHMMs on standardised, PCA-reduced tactile moment and joint sequences.",
        capabilities=("modalities", "search_predict"),
        options={"joints": (True, False)},
        # Measured on 2 cores: 1-4 s per grid point and fold; one repeat of any protocol by default.
        budget={"*": 1},
    )

    # Smaller than the thesis' search (2-6 states, 2-5 mixtures): every point costs two Baum-Welch
    # fits per inner fold, 1-4 s on 50-150 sequences with hmmlearn here.
    param_grid = {"n_states": [2, 3, 4]}

    def __init__(self, n_states=3, n_mix=2, topology="left-right", joints=True, random_state=0):
        self.n_states = n_states
        self.n_mix = n_mix
        self.topology = topology
        self.joints = joints
        self.random_state = random_state

    def modalities(self) -> set[str]:
        return MomentFeatures(joints=self.joints, frames="sequence").modalities()

    def _sequences(self, X):
        return MomentFeatures(representation="raw", joints=self.joints, frames="sequence").transform(X)

    def _reducers(self, seqs, n_pads):
        """Scaler and PCA (95 %, moments and joints apart) fitted on training sequences."""
        n_moments = 6 * n_pads
        groups = [list(range(n_moments))] + ([list(range(n_moments, seqs[0].shape[1]))] if self.joints else [])
        scaler = SequenceScaler().fit(seqs)
        return scaler, SequencePCA(0.95, groups=groups).fit(scaler.transform(seqs))

    def _two_hmm(self, **params):
        kw = dict(n_states=self.n_states, n_mix=self.n_mix, topology=self.topology, random_state=self.random_state)
        return TwoHMMClassifier(**{**kw, **params})

    def fit(self, X, y):
        seqs = self._sequences(X)
        self.scaler_, self.pca_ = self._reducers(seqs, len(X.hand.pads))
        self.model_ = self._two_hmm().fit(self.pca_.transform(self.scaler_.transform(seqs)), np.asarray(y))
        self.classes_ = self.model_.classes_
        return self

    def _z(self, X):
        check_is_fitted(self, "model_")
        return self.pca_.transform(self.scaler_.transform(self._sequences(X)))

    def decision_function(self, X):
        return self.model_.decision_function(self._z(X))

    def predict_proba(self, X):
        return self.model_.predict_proba(self._z(X))

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def search_predict(self, X, y, folds, grid, method):
        """Out-of-fold predictions for every grid point; scaler and PCA fitted once per inner fold.

        As the harness fits points one by one (``GridSearchCV(error_score=nan)``): a point whose
        Baum-Welch fit fails on a fold (a degenerate start probability on few sequences) is NaN
        there, and ranks last; the other points are unaffected.
        """
        y = np.asarray(y)
        seqs = self._sequences(X)
        out = np.full((len(grid), len(X)), np.nan)
        for train, test in folds:
            scaler, pca = self._reducers([seqs[i] for i in train], len(X.hand.pads))
            Zt = pca.transform(scaler.transform([seqs[i] for i in train]))
            Zs = pca.transform(scaler.transform([seqs[i] for i in test]))
            for g, params in enumerate(grid):
                try:
                    model = self._two_hmm(**params).fit(Zt, y[train])
                    proba = model.predict_proba(Zs)
                except ValueError:  # hmmlearn's "startprob_ must sum to 1 (got nan)" and kin
                    continue
                out[g, test] = model.classes_[np.argmax(proba, axis=1)] if method == "predict" else proba[:, 1]
        return out
