"""Verdict statistics: corrected intervals, paired and unpaired comparisons, Wilson intervals."""

import numpy as np
import pytest
from scipy import stats

from graspbench.harness.statistics import (
    HELD,
    INCONCLUSIVE,
    NOT_HELD,
    UNDERPOWERED,
    Comparison,
    Estimate,
    at_least,
    combine,
    greater,
    holm,
    margin_test,
    proportion_above,
    wilson,
)


def test_the_estimate_uses_the_corrected_resampled_variance():
    scores = [0.70, 0.80, 0.75, 0.85, 0.65, 0.72]
    e = Estimate.of(scores, test_fraction=0.2)
    assert e.se == pytest.approx(np.sqrt((1 / 6 + 0.25) * np.var(scores, ddof=1)))
    assert e.n == 6 and e.interval()[0] < e.mean < e.interval()[1]
    assert Estimate.of([np.nan, 0.8, None, 0.6], test_fraction=0.2).n == 2


def test_greater_is_held_reversed_or_inconclusive_by_the_one_sided_bounds(seed):
    rng = np.random.default_rng(seed)
    base = 0.7 + rng.normal(0, 0.02, 50)
    assert greater(base + 0.10, base + rng.normal(0, 0.01, 50), test_fraction=0.2).verdict == HELD
    assert greater(base - 0.10, base, test_fraction=0.2).verdict == NOT_HELD
    assert greater(base + rng.normal(0, 0.05, 50), base, test_fraction=0.2).verdict == INCONCLUSIVE


def test_paired_scores_see_a_difference_that_two_separate_estimates_cannot(seed):
    rng = np.random.default_rng(seed)
    folds = 0.7 + rng.normal(0, 0.08, 20)  # fold difficulty dominates, the gap is small and constant
    a, b = folds + 0.02, folds
    assert greater(a, b, test_fraction=0.2).verdict == HELD
    unpaired = greater(Estimate.of(a, test_fraction=0.2), Estimate.of(b, test_fraction=0.2))
    assert unpaired.verdict == INCONCLUSIVE and unpaired.se > 5 * greater(a, b, test_fraction=0.2).se


def test_at_least_tolerates_the_margin_and_rejects_a_clear_loss(seed):
    rng = np.random.default_rng(seed)
    base = 0.8 + rng.normal(0, 0.01, 40)
    assert at_least(base - 0.005, base, delta=0.02, test_fraction=0.2).verdict == HELD
    assert at_least(base - 0.10, base, delta=0.02, test_fraction=0.2).verdict == NOT_HELD
    assert greater(base - 0.005, base, test_fraction=0.2).verdict != HELD


def test_at_least_fails_only_on_a_loss_beyond_the_margin(seed):
    """A - B >= -delta: a small, certain loss inside the margin holds; one certainly beyond it fails;
    one whose interval straddles -delta is undecided (the old test called a loss of 0.01 "not held")."""
    rng = np.random.default_rng(seed)
    base = 0.8 + rng.normal(0, 0.01, 40)
    inside = at_least(base - 0.01 + rng.normal(0, 0.001, 40), base, delta=0.02, test_fraction=0.2)
    assert inside.high < 0 and inside.verdict == HELD
    beyond = at_least(base - 0.04 + rng.normal(0, 0.001, 40), base, delta=0.02, test_fraction=0.2)
    assert beyond.high < -0.02 and beyond.verdict == NOT_HELD and beyond.p_against < 0.05
    edge = at_least(base - 0.02 + rng.normal(0, 0.01, 40), base, delta=0.02, test_fraction=0.2)
    assert edge.low < -0.02 < edge.high and edge.verdict == INCONCLUSIVE


def _claim(diff: float, se: float, n: int = 50) -> Comparison:
    return greater(Estimate(diff, se, n), Estimate(0.0, 0.0, n))


def test_combine_holds_when_every_part_holds_and_fails_only_after_holm():
    held, unsure, clear_fail, borderline = (
        _claim(0.05, 0.01),
        _claim(0.0, 0.01),
        _claim(-0.05, 0.01),
        _claim(-0.02, 0.011),
    )
    assert combine([held, held]) == HELD  # intersection-union: each at 5 %, no correction
    assert combine([held, unsure]) == INCONCLUSIVE
    assert combine([held, unsure, clear_fail]) == NOT_HELD
    assert borderline.verdict == NOT_HELD and 0.005 < borderline.p_against < 0.05
    assert combine([borderline]) == NOT_HELD
    assert combine([held] * 9 + [borderline]) == INCONCLUSIVE  # p ~0.04 is not below 0.05 / 10
    assert combine([held] * 9 + [clear_fail]) == NOT_HELD
    assert combine([]) == INCONCLUSIVE
    with pytest.raises(TypeError):
        combine([HELD, HELD])  # bare verdicts carry no p-values to correct


def test_holm_steps_down():
    assert holm([0.001, 0.02, 0.04]).tolist() == [True, True, True]  # 0.001<0.05/3, 0.02<0.05/2, 0.04<0.05
    assert holm([0.001, 0.03, 0.04]).tolist() == [True, False, False]  # 0.03 > 0.025 stops the steps
    assert holm([0.02] * 3).tolist() == [False] * 3


def test_holm_rejects_what_statsmodels_rejects_on_random_families(monkeypatch):
    import gc

    from statsmodels.stats.multitest import multipletests

    monkeypatch.setattr(gc, "collect", lambda *a: 0)  # statsmodels' Holm collects on every call (why holm is ours)
    rng = np.random.default_rng(0)
    for _ in range(500):
        m = int(rng.integers(1, 12))
        p = rng.choice([rng.uniform(0, 0.1, m), rng.uniform(0, 1, m), np.round(rng.uniform(0, 0.05, m), 2)])
        alpha = float(rng.choice([0.05, 0.1]))
        assert holm(p, alpha).tolist() == multipletests(p, alpha=alpha, method="holm")[0].tolist(), (p, alpha)
    assert holm([]).tolist() == []
    assert holm([0.01, float("nan")]).tolist() == [True, False]  # an undefined p is never a rejection


def test_wilson_matches_the_textbook_values():
    assert wilson(0, 20) == pytest.approx((0.0, 0.1611), abs=1e-4)
    assert wilson(5, 20) == pytest.approx((0.1119, 0.4687), abs=1e-4)
    assert np.isnan(wilson(0, 0)[0])


def test_the_thesis_margin_test_accepts_a_drop_larger_than_the_margin(seed):
    rng = np.random.default_rng(seed)
    full = 0.95 + rng.normal(0, 0.01, 50)
    assert margin_test(full, 0.80 + rng.normal(0, 0.01, 50))["accepted"]
    assert not margin_test(full, 0.92 + rng.normal(0, 0.01, 50))["accepted"]


def test_the_minimal_detectable_difference_is_what_the_test_calls_held_four_times_in_five(seed):
    """Per-unit differences with a true gap equal to the MDD are called held in about 80 % of repeated
    experiments, a gap of a third of it in far fewer. The units share an offset, as resampled folds
    do (overlapping training sets), of the size the corrected variance allows for (Nadeau & Bengio)."""
    rng = np.random.default_rng(seed)
    n, sigma, tf = 20, 0.03, 0.2
    se = sigma * np.sqrt(1 / n + tf / (1 - tf))
    mdd = _claim(0.0, se, n + 1).mdd()
    assert mdd == pytest.approx((stats.t.ppf(0.95, n) + stats.t.ppf(0.8, n)) * se)

    def shared():  # the fold-overlap term: its variance is tf / (1 - tf) of a unit's
        return rng.normal(0, sigma * np.sqrt(tf / (1 - tf)))

    def held(gap):
        return np.mean(
            [
                greater(gap + shared() + rng.normal(0, sigma, n), np.zeros(n), test_fraction=tf).verdict == HELD
                for _ in range(400)
            ]
        )

    assert 0.6 < held(mdd) < 0.95
    assert held(mdd / 3) < 0.4
    assert "detectable at 80 % power" in _claim(0.01, se).text()


def _with_effect(c: Comparison, effect: float, grasps: int = 100) -> Comparison:
    from dataclasses import replace

    return replace(c, effect=effect, grasps=grasps)


def test_an_undecided_claim_is_underpowered_only_where_its_test_could_not_see_the_thesis_effect(seed):
    rng = np.random.default_rng(seed)
    noisy = greater(rng.normal(0.01, 0.2, 10), np.zeros(10), test_fraction=0.0)  # mdd ~0.2
    tight = greater(rng.normal(0.0, 0.01, 10), np.zeros(10), test_fraction=0.0)  # mdd ~0.01
    assert noisy.verdict == tight.verdict == INCONCLUSIVE
    assert combine([_with_effect(noisy, 0.05)]) == UNDERPOWERED  # mdd > 2 x 0.05
    assert combine([_with_effect(tight, 0.05)]) == INCONCLUSIVE  # it would have seen 0.05: the effect is not there
    assert combine([noisy]) == INCONCLUSIVE  # no thesis effect: nothing to say about power
    # a claim that fails on its own (not after Holm) keeps the finding inconclusive, never underpowered
    edge = greater(Estimate(-0.02, 0.011, 50), Estimate(0.0, 0.0, 50))
    assert (
        edge.verdict == NOT_HELD
        and combine([_with_effect(edge, 0.05)] * 2 + [_with_effect(noisy, 0.05)]) == INCONCLUSIVE
    )
    # underpowered never replaces held or not held
    held = greater(rng.normal(0.5, 0.01, 10), np.zeros(10), test_fraction=0.0)
    assert combine([_with_effect(held, 0.001)]) == HELD
    c = _with_effect(noisy, 0.05, grasps=600)
    assert c.grasps_needed() == pytest.approx(600 * (c.mdd() / 0.05) ** 2) and "underpowered: about" in c.text()
    between = _with_effect(noisy, 0.05, grasps=None)  # a test between objects: no grasp count says it
    assert between.underpowered() and between.grasps_needed() is None and "no grasp count" in between.text()
    # not underpowered where the thesis' own effect fails the claim, or where the data exclude it
    assert not _with_effect(noisy, -0.01).underpowered()
    below = _with_effect(greater(rng.normal(-0.05, 0.2, 10), np.zeros(10), test_fraction=0.0), 0.5)
    assert below.verdict == INCONCLUSIVE and below.high < 0.5 and not below.underpowered()
    assert "the data exclude it" in below.text()
    # a non-inferiority claim's room is the thesis' effect beyond its (negative) threshold
    ni = _with_effect(at_least(rng.normal(0, 0.2, 10), np.zeros(10), delta=0.02, test_fraction=0.0), 0.01)
    assert ni.room() == pytest.approx(0.03)


@pytest.mark.parametrize(
    ("k", "n", "verdict"), [(40, 100, HELD), (5, 100, NOT_HELD), (3, 12, INCONCLUSIVE), (0, 0, INCONCLUSIVE)]
)
def test_a_share_above_a_rate_reads_the_exact_binomial_bounds(k, n, verdict):
    c = proportion_above(k, n, 0.2, claim="share > 0.2")
    assert c.verdict == verdict
    if n:
        assert c.p_for == pytest.approx(stats.binomtest(k, n, 0.2, alternative="greater").pvalue)
        assert (c.low > 0) == (c.p_for < 0.05) and (c.high < 0) == (c.p_against < 0.05)
    else:
        assert "nothing to test" in c.text() and not c.underpowered()
