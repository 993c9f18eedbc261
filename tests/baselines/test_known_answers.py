"""Each baseline recovers an answer known by construction."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.special import expit
from sklearn.model_selection import StratifiedKFold, cross_val_score

import graspbench
from baselines.adaboost import AdaBoostStability
from baselines.hmm import TwoHMMClassifier
from baselines.klr import KernelLogisticRegression, klr_objective, newton_klr, product_kernel
from baselines.neural import GRUStability
from baselines.svm import SVMStability


def test_klr_newton_matches_an_independent_scipy_fit():
    rng = np.random.default_rng(0)
    X = np.concatenate(
        [rng.normal(size=(60, 30)), rng.normal(0, 0.05, (60, 3)), rng.normal(size=(60, 4)), rng.uniform(0, 3, (60, 1))],
        axis=1,
    )
    X[:, 33:37] /= np.linalg.norm(X[:, 33:37], axis=1, keepdims=True)
    y = (X[:, 0] + X[:, 30] * 20 + rng.normal(0, 0.5, 60) > 0).astype(float)
    K = product_kernel(X, X, n_tactile=30, variant="tactile+pose", sigma_t=3.0, sigma_p=0.05, sigma_o=5.0, sigma_a=1.0)
    c = 0.05
    v = newton_klr(K, y, c)

    def fun(v):
        f = K @ v
        return klr_objective(v, K, y, c), K @ (expit(f) - y) + 2 * c * K @ v

    ref = minimize(
        fun, np.zeros(len(y)), jac=True, method="L-BFGS-B", options={"gtol": 1e-12, "ftol": 1e-15, "maxiter": 10000}
    )
    assert klr_objective(v, K, y, c) <= ref.fun + 1e-9
    np.testing.assert_allclose(expit(K @ v), expit(K @ ref.x), atol=1e-6)


def test_klr_nystroem_approximates_the_exact_fit():
    rng = np.random.default_rng(1)

    def draw(n):  # two informative tactile columns, the rest silent
        return np.concatenate([rng.normal(size=(n, 2)), np.zeros((n, 36))], axis=1)

    X = draw(400)
    y = (X[:, 0] * X[:, 1] > 0).astype(int)  # XOR-like: not linear, needs the kernel
    exact = KernelLogisticRegression(variant="tactile", sigma_t=0.7, c=0.001).fit(X, y)
    approx = KernelLogisticRegression(
        variant="tactile", sigma_t=0.7, c=0.001, nystroem_threshold=100, n_landmarks=200
    ).fit(X, y)
    assert approx.landmarks_ is not None and exact.landmarks_ is None
    test = draw(300)
    truth = (test[:, 0] * test[:, 1] > 0).astype(int)
    assert (exact.predict(test) == truth).mean() > 0.8
    assert (approx.predict(test) == exact.predict(test)).mean() > 0.9


def _sample_hmm(rng, means, trans, n, length):
    out = []
    for _ in range(n):
        state, seq = 0, []
        for _ in range(length):
            seq.append(rng.normal(means[state], 0.3))
            state = rng.choice(len(trans), p=trans[state])
        out.append(np.array(seq))
    return out


@pytest.mark.parametrize("topology", ["left-right", "ergodic"])
def test_two_hmm_classifier_separates_sequences_of_two_known_hmms(topology):
    rng = np.random.default_rng(2)
    trans = np.array([[0.8, 0.2, 0.0], [0.0, 0.8, 0.2], [0.0, 0.0, 1.0]])
    stable_means = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    unstable_means = np.array([[0.0, 0.0], [1.0, -1.0], [2.0, -2.0]])  # same start, diverging later
    X = _sample_hmm(rng, stable_means, trans, 40, 20) + _sample_hmm(rng, unstable_means, trans, 40, 20)
    y = np.array([1] * 40 + [0] * 40)
    clf = TwoHMMClassifier(n_states=3, n_mix=2, topology=topology).fit(X, y)
    Xt = _sample_hmm(rng, stable_means, trans, 30, 20) + _sample_hmm(rng, unstable_means, trans, 30, 20)
    yt = np.array([1] * 30 + [0] * 30)
    assert (clf.predict(Xt) == yt).mean() > 0.95
    proba = clf.predict_proba(Xt)
    assert np.allclose(proba.sum(axis=1), 1) and (clf.decision_function(Xt)[yt == 1] > 0).mean() > 0.95


@pytest.fixture(scope="module")
def synthetic_120(tmp_path_factory, seed):
    from graspbench.data.synthetic import write_synthetic_dataset

    return write_synthetic_dataset(tmp_path_factory.mktemp("s120") / "s", n_episodes=120, seed=seed, frames=(2, 3))


@pytest.mark.parametrize("cls", [AdaBoostStability, SVMStability, GRUStability])
def test_baselines_recover_the_synthetic_rule(cls, synthetic_120):
    """The synthetic episodes' label is a noisy rule of contact strength and closure (graspbench.data.synthetic)."""
    ds = synthetic_120
    scores = cross_val_score(cls(), ds, ds.labels, cv=StratifiedKFold(5, shuffle=True, random_state=0))
    majority = max(ds.labels.mean(), 1 - ds.labels.mean())
    assert scores.mean() > majority + 0.1, (scores, majority)


def test_compiled_adaboost_gives_the_pipelines_numbers(synthetic_root):
    ds = graspbench.load(synthetic_root)
    est = AdaBoostStability(n_estimators=50).fit(ds[:24], ds.labels[:24])
    np.testing.assert_allclose(est.predict_proba(ds[24:]), est.pipeline_.predict_proba(ds[24:]), atol=1e-12)


def test_svm_on_its_precomputed_gram_is_sklearns_rbf_svm(synthetic_root):
    """The precomputed-kernel SVM equals SVC(kernel="rbf") with the same Platt folds on the same features."""
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.model_selection import StratifiedKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    from graspbench.features import MomentFeatures

    ds = graspbench.load(synthetic_root)
    est = SVMStability(gamma=0.05, C=2.0).fit(ds[:24], ds.labels[:24])
    ref = make_pipeline(
        MomentFeatures(),
        StandardScaler(),
        CalibratedClassifierCV(
            SVC(kernel="rbf", gamma=0.05, C=2.0),
            method="sigmoid",
            ensemble=False,
            cv=StratifiedKFold(3, shuffle=True, random_state=0),
        ),
    ).fit(ds[:24], ds.labels[:24])
    np.testing.assert_allclose(est.predict_proba(ds[24:]), ref.predict_proba(ds[24:]), atol=1e-7)
    np.testing.assert_array_equal(
        est.predict(ds[24:]), ref.steps[-1][1].calibrated_classifiers_[0].estimator.predict(ref[:-1].transform(ds[24:]))
    )


@pytest.mark.parametrize("threshold", [10_000, 100])  # exact, then Nystroem
def test_klr_torch_backend_gives_the_numpy_fit(threshold):
    rng = np.random.default_rng(3)
    X = np.concatenate([rng.normal(size=(300, 2)), np.zeros((300, 36))], axis=1)
    y = (X[:, 0] > X[:, 1]).astype(int)
    kw = dict(variant="tactile", sigma_t=1.0, c=0.01, nystroem_threshold=threshold, n_landmarks=150)
    a = KernelLogisticRegression(backend="numpy", **kw).fit(X, y)
    b = KernelLogisticRegression(backend="torch", **kw).fit(X, y)
    np.testing.assert_allclose(a.predict_proba(X), b.predict_proba(X), atol=1e-8)
