"""Which ``test_fraction`` gives the learning curve's paired claim (score at the large training size >
score at the small one, paired per hold-out; ``finding_sample_size``) an honest one-sided 95 % bound?

The design, as the ``learning_curve`` protocol runs it: a dataset of N grasps, half per class; J = 20
hold-outs, each a random stratified test set of f_h = 0.2 of N; from each hold-out's other 80 %, one
random order per class whose first m_small and first m_large grasps are the two training sets (nested,
as the protocol draws them); each model scored by balanced accuracy on its hold-out's test set.

The world, with a known truth: two Gaussian classes in d = 5 with identity covariance and means 2
apart along one axis (Bayes accuracy 0.84), learnt by the nearest class mean. A trained (w, b) has the
analytic balanced accuracy mean_c Phi(+-(w.mu_c + b) / |w|); the truth E[acc | m per class] averages
it over 20,000 training sets (their class means drawn as N(mu_c, I / m), which is all the learner
sees of m Gaussian draws). Every simulated hold-out difference is then an unbiased estimate of the
true gain, and the coverage of a bound is the share of 400 experiments whose bound lies below it.

Three corrections of the variance s^2 (1/J + r), ``greater``'s, compared (r = f / (1 - f)):
(a) f = 0, the naive paired t; (b) f = f_h = 0.2, r = 0.25; (c) the two sizes' mean of
n_test / (n_test + n_train), as the finding passed (0.54 / 0.78 here, r = 1.18 / 3.5).

Measured, coverage / power (power = share of bounds above 0); first 5,000 experiments, then in
brackets this file's 400 (seed 0):

========================  =========  ====================  ====================  ========  ==========
world                     true acc   (a) r = 0             (b) r = 0.25          (c) old   rho
========================  =========  ====================  ====================  ========  ==========
N 600, 25 vs 100 / class  .829→.838  .935/.55 (.945/.60)   1.00/.03 (1.00/.02)   1.00/.00  .014 (.008)
N 400, 5 vs 20 / class    .784→.826  .956/.98 (.950/.98)   1.00/.24 (1.00/.22)   1.00/.00  .006 (.008)
========================  =========  ====================  ====================  ========  ==========

rho, the correlation between two hold-outs' differences, is 1 - E[s^2] / E[(d - truth)^2], the
variance model's own (Nadeau & Bengio: E[s^2] = (1 - rho) sigma^2, Var(mean) = sigma^2 (rho + (1 -
rho) / J)). It is 0.01-0.02, far below f_h: two hold-outs share a fifth of their test grasps, but
the difference on a shared grasp comes from two different pairs of classifiers (two hold-outs' sets
of 25 per class share 2 grasps, of 100 about 33), so little of it is shared. Hence (b) is honest but
conservative (coverage 1.00, its bound about twice as far below the mean as needed): it is Nadeau &
Bengio's n_test / n_train for the case where every hold-out trains on its whole 80 %; training on
subsets of it made hold-outs less alike in every world tried (also d = 20 and 50, 50 vs 200 per
class). (a) undercovers where rho is not small against 1 / J (0.935 at 25 vs 100); r = rho / (1 -
rho) covers at about 0.96. (c) assumes rho of 0.54-0.78 and holds nothing.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtr

from graspbench.harness.statistics import greater

D, DELTA, J, F_H = 5, 2.0, 20, 0.2
EXPERIMENTS = 400  # binomial SE of a 95 % coverage: sqrt(.95 * .05 / 400) = 0.011; 0.92 is 2.8 SE below
TRUTH_DRAWS = 20_000  # Monte Carlo SE of the true gain < 1e-4, far below any bound's width
WORLDS = {  # the finding's sizes, where m_large fills 42 % of a class's training part; and small sizes
    "N600-25v100": (600, 25, 100),
    "N400-5v20": (400, 5, 20),
}
COVERS = 0.92


def _means():
    mu = np.zeros((2, D))
    mu[1, 0] = DELTA
    return mu


def _fit(centres):
    """The nearest class mean from the class centres (..., 2, d): w.x + b > 0 is class 1."""
    w = centres[..., 1, :] - centres[..., 0, :]
    return w, -0.5 * np.einsum("...d,...d->...", w, centres[..., 0, :] + centres[..., 1, :])


def _true_accuracy(m, rng):
    """E[balanced accuracy | m per class], averaged analytically over training sets from the population."""
    mu = _means()
    w, b = _fit(mu + rng.normal(size=(TRUTH_DRAWS, 2, D)) / np.sqrt(m))
    norm = np.linalg.norm(w, axis=-1)
    return float((0.5 * (ndtr((w @ mu[1] + b) / norm) + ndtr(-(w @ mu[0] + b) / norm))).mean())


def _experiments(n, sizes, rng, chunk=50):
    """Per-hold-out balanced accuracy, (experiments, J) per size, of the design in the module docstring."""
    mu, per_class = _means(), n // 2
    n_test = round(F_H * per_class)
    scores = {m: [] for m in sizes}
    for start in range(0, EXPERIMENTS, chunk):
        e = min(chunk, EXPERIMENTS - start)
        data = rng.normal(size=(e, 1, 2, per_class, D)) + mu[:, None, :]
        order = np.argsort(rng.random((e, J, 2, per_class)), axis=-1)[..., : n_test + max(sizes)]
        drawn = np.take_along_axis(data, order[..., None], axis=3)  # test first, then the nested training sets
        test = drawn[..., :n_test, :]
        for m in sizes:
            w, b = _fit(drawn[..., n_test : n_test + m, :].mean(axis=3))
            side = np.einsum("ejcnd,ejd->ejcn", test, w) + b[..., None, None]
            scores[m].append(0.5 * ((side[:, :, 0] < 0).mean(-1) + (side[:, :, 1] > 0).mean(-1)))
    return {m: np.concatenate(s) for m, s in scores.items()}


@pytest.fixture(scope="module", params=list(WORLDS))
def world(request, seed):
    n, small, large = WORLDS[request.param]
    rng = np.random.default_rng([seed, n, small, large])
    truth = _true_accuracy(large, rng) - _true_accuracy(small, rng)
    scores = _experiments(n, (small, large), rng)
    diffs = scores[large] - scores[small]
    n_test = round(F_H * n)
    old = np.mean([n_test / (n_test + 2 * m) for m in (small, large)])  # what the finding passed, per size
    fractions = {"naive": 0.0, "hold-out": F_H, "old": old}
    lows = {
        k: np.array([greater(a, b, test_fraction=f).low for a, b in zip(scores[large], scores[small])])
        for k, f in fractions.items()
    }
    rho = 1 - diffs.var(axis=1, ddof=1).mean() / ((diffs - truth) ** 2).mean()
    lows["rho"] = np.array(
        [greater(a, b, test_fraction=rho).low for a, b in zip(scores[large], scores[small])]
    )  # f = rho gives r = rho / (1 - rho), the variance model's own correction
    coverage = {k: float((low < truth).mean()) for k, low in lows.items()}
    power = {k: float((low > 0).mean()) for k, low in lows.items()}
    return dict(name=request.param, truth=truth, diffs=diffs, rho=rho, coverage=coverage, power=power)


def test_the_simulated_design_estimates_the_true_gain_without_bias(world):
    """Each hold-out's test set is disjoint from its training sets, so its difference is unbiased: the
    coverage below is of the variance, not of a biased mean."""
    means = world["diffs"].mean(axis=1)
    assert world["truth"] > 0
    assert abs(means.mean() - world["truth"]) < 4 * means.std(ddof=1) / np.sqrt(len(means))


def test_the_hold_outs_test_fraction_covers_and_keeps_the_power_the_old_fraction_loses(world):
    """f_h = 0.2 (ratio 0.25) covers; the old fraction (ratio 1.2-3.5) covers too but never holds."""
    cov, power = world["coverage"], world["power"]
    assert cov["hold-out"] >= COVERS, world
    assert power["old"] <= 0.01, world
    assert power["hold-out"] >= power["old"] + (0.1 if world["truth"] > 0.03 else 0.0), world


def test_hold_outs_differences_correlate_far_less_than_the_test_overlap(world):
    """rho ~ 0.01-0.02 < f_h: f_h is an upper bound here, and the model's own ratio rho / (1 - rho)
    covers. The naive paired t (ratio 0) is close but not honest: 0.935 at 25 vs 100 over 5,000."""
    assert 0 < world["rho"] < F_H / 4, world
    assert world["coverage"]["rho"] >= COVERS, world
    assert world["coverage"]["naive"] <= world["coverage"]["hold-out"], world
    assert world["power"]["naive"] >= world["power"]["hold-out"], world
