"""The grasp bootstrap of figure 4.12's pAUC difference: exact against scikit-learn on every resample, and
in a world with a known truth its lower bound covers the truth about as often as it says, where the
per-repeat Nadeau & Bengio bound it replaces does not (the repeats re-use the same grasps)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, stats
from sklearn.metrics import roc_auc_score

from experiments.reproduce.resampling import bootstrap_pauc_difference, partial_auc, partial_auc_counts
from graspbench.harness.statistics import greater

MAX_FPR = 0.2


@pytest.mark.parametrize("case", range(6))
def test_every_resample_equals_sklearn_on_the_repeated_sample(case):
    rng = np.random.default_rng(case)
    n = int(rng.integers(10, 61))
    y = (rng.random(n) < rng.uniform(0.2, 0.8)).astype(int)
    y[:2] = 0, 1
    scores = np.round(rng.normal(y * rng.uniform(0, 2), 1), 1)  # one decimal: many ties, within and across classes
    counts = rng.multinomial(n, np.full(n, 1 / n), size=20)
    for max_fpr in (MAX_FPR, (0.05, 0.1, 0.3, 0.5, 0.75, 1.0)[case]):
        got = partial_auc_counts(y, scores, counts, max_fpr)
        for c, g in zip(counts, got):
            yc = np.repeat(y, c)
            if len(np.unique(yc)) < 2:
                assert np.isnan(g)
                continue
            assert g == pytest.approx(roc_auc_score(yc, np.repeat(scores, c), max_fpr=max_fpr), abs=1e-12)


@pytest.mark.parametrize("case", range(4))
def test_the_identity_resample_is_sklearn_on_the_sample(case):
    rng = np.random.default_rng(100 + case)
    y = np.r_[np.ones(20), np.zeros(20)].astype(int)
    scores = np.round(rng.normal(y, 1), 1)
    expected = roc_auc_score(y, scores, max_fpr=MAX_FPR)
    assert partial_auc(y, scores) == pytest.approx(expected, abs=1e-12)
    assert partial_auc_counts(y, scores, np.ones((1, 40), int))[0] == pytest.approx(expected, abs=1e-12)


def test_a_resample_without_one_class_is_nan():
    y = np.array([0, 0, 0, 1, 1, 1])
    scores = np.array([0.1, 0.4, 0.35, 0.8, 0.4, 0.9])
    got = partial_auc_counts(y, scores, [[2, 2, 2, 0, 0, 0], [0, 0, 0, 1, 3, 2], [1, 1, 1, 1, 1, 1]])
    assert np.isnan(got[:2]).all() and got[2] == pytest.approx(roc_auc_score(y, scores, max_fpr=MAX_FPR), abs=1e-12)


def test_the_resample_keeps_the_class_counts():
    """With 2 positives in 32, an unstratified resample drops both in one replicate of 8: a NaN pAUC."""
    rng = np.random.default_rng(3)
    y = np.r_[np.ones(2), np.zeros(30)].astype(int)
    a, b = rng.normal(y, 1, size=(3, 32)), rng.normal(y, 1, size=(3, 32))
    assert np.isfinite(bootstrap_pauc_difference(y, a, b, n_boot=500)["replicates"]).all()


def test_identical_repeats_change_nothing_and_a_seed_fixes_the_replicates():
    rng = np.random.default_rng(7)
    y = np.r_[np.ones(20), np.zeros(20)].astype(int)
    a, b = rng.normal(1.2 * y, 1), rng.normal(0.6 * y, 1)
    one = bootstrap_pauc_difference(y, a[None], b[None], n_boot=300, seed=5)
    six = bootstrap_pauc_difference(y, np.tile(a, (6, 1)), np.tile(b, (6, 1)), n_boot=300, seed=5)
    assert six["diff"] == pytest.approx(one["diff"], abs=1e-12) and six["se"] == pytest.approx(one["se"], abs=1e-12)
    assert one["diff"] == pytest.approx(partial_auc(y, a) - partial_auc(y, b), abs=1e-12)
    assert one["n"] == 40 and one["replicates"].shape == (300,) and one["se"] > 0
    again = bootstrap_pauc_difference(y, a[None], b[None], n_boot=300, seed=5)
    assert np.array_equal(again["replicates"], one["replicates"])
    assert not np.array_equal(
        bootstrap_pauc_difference(y, a[None], b[None], n_boot=300, seed=6)["replicates"], one["replicates"]
    )


MU_A, MU_B, RHO, JITTER, R, PER_CLASS = 1.5, 0.8, 0.6, 0.3, 10, 20


def _binormal_pauc(d: float, max_fpr: float = MAX_FPR) -> float:
    """Standardised pAUC of positives ~ N(d, 1) against negatives ~ N(0, 1): TPR = Phi(d + Phi^-1(FPR))."""
    area = integrate.quad(lambda t: stats.norm.cdf(d + stats.norm.ppf(t)), 0, max_fpr)[0]
    return 0.5 * (1 + (area - max_fpr**2 / 2) / (max_fpr - max_fpr**2 / 2))


def _experiment(rng, per_class: int = PER_CLASS, repeats: int = R):
    """One object's grasps scored by A and B: grasp noise shared by the models (correlation RHO), plus a
    small retraining jitter drawn afresh for each repeat. Every repeat's scores ~ N(mu y, 1 + JITTER^2)."""
    y = np.r_[np.ones(per_class), np.zeros(per_class)].astype(int)
    n = len(y)
    shared = rng.normal(size=n)
    noise = lambda: RHO * shared + np.sqrt(1 - RHO**2) * rng.normal(size=n)
    a = MU_A * y + noise() + JITTER * rng.normal(size=(repeats, n))
    b = MU_B * y + noise() + JITTER * rng.normal(size=(repeats, n))
    return y, a, b


def test_the_bootstrap_bound_covers_the_truth_and_the_per_repeat_bound_does_not(seed):
    scale = np.sqrt(1 + JITTER**2)
    truth = _binormal_pauc(MU_A / scale) - _binormal_pauc(MU_B / scale)
    y, a, b = _experiment(np.random.default_rng(seed), per_class=200_000, repeats=1)
    assert partial_auc(y, a[0]) - partial_auc(y, b[0]) == pytest.approx(truth, abs=0.005)  # sd ~0.001 at 200k
    assert truth > 0.1

    rng = np.random.default_rng(seed)
    q = stats.t.ppf(0.95, 2 * PER_CLASS - 1)
    n_exp, boot, old = 250, 0, 0
    for e in range(n_exp):
        y, a, b = _experiment(rng)
        r = bootstrap_pauc_difference(y, a, b, n_boot=200, seed=e)
        boot += r["diff"] - q * r["se"] < truth
        per_repeat = [np.array([partial_auc(y, s) for s in x]) for x in (a, b)]
        old += greater(*per_repeat, test_fraction=0.2).low < truth
    boot, old = boot / n_exp, old / n_exp
    print(f"coverage of the one-sided 95 % lower bound: bootstrap {boot:.3f}, per-repeat Nadeau-Bengio {old:.3f}")
    # Over 2000 experiments this world gives 0.93 (bootstrap: its se runs ~6 % small at 20 + 20 grasps) and 0.71
    # (per-repeat: se ~3x too small). At 250 experiments the binomial sd is 0.016 and 0.029: the bounds below sit
    # 2.5 and 3 sd from those, and fail a bootstrap whose coverage is 0.85 or a per-repeat bound near nominal.
    assert boot >= 0.89
    assert old <= 0.80
