"""Verdict statistics: corrected intervals, paired and unpaired comparisons, Wilson intervals."""

import numpy as np
import pytest

from graspbench.harness.statistics import (
    HELD,
    INCONCLUSIVE,
    NOT_HELD,
    Estimate,
    at_least,
    combine,
    greater,
    margin_test,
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


def test_combine_needs_every_part_to_hold_and_one_failure_fails_it():
    assert combine([HELD, HELD]) == HELD
    assert combine([HELD, INCONCLUSIVE]) == INCONCLUSIVE
    assert combine([HELD, INCONCLUSIVE, NOT_HELD]) == NOT_HELD
    assert combine([]) == INCONCLUSIVE


def test_wilson_matches_the_textbook_values():
    assert wilson(0, 20) == pytest.approx((0.0, 0.1611), abs=1e-4)
    assert wilson(5, 20) == pytest.approx((0.1119, 0.4687), abs=1e-4)
    assert np.isnan(wilson(0, 0)[0])


def test_the_thesis_margin_test_accepts_a_drop_larger_than_the_margin(seed):
    rng = np.random.default_rng(seed)
    full = 0.95 + rng.normal(0, 0.01, 50)
    assert margin_test(full, 0.80 + rng.normal(0, 0.01, 50))["accepted"]
    assert not margin_test(full, 0.92 + rng.normal(0, 0.01, 50))["accepted"]
