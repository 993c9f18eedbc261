"""Statistics that turn result records into a finding's verdict: held, not held or inconclusive.

Scores of resampled splits are not independent (training sets overlap), so every interval here
uses Nadeau & Bengio's (2003) corrected variance, s^2 (1/J + n_test/n_train), as
:func:`graspbench.harness.metrics.corrected_ttest` does, with a t distribution on J - 1 degrees of
freedom. A comparison of two records on the *same* splits is paired per unit; of two records on
different episodes (level 1 against level 2, say), the two corrected variances add (Welch).

A claim "A > B" is *held* when the one-sided 95 % lower bound of A - B is above 0, *not held* when
the upper bound is below 0, else *inconclusive*. A claim "A >= B" (at least as good) is a
non-inferiority test with margin ``delta``: held when the lower bound is above -delta, not held
when the upper bound is below -delta (a loss larger than the margin), else inconclusive.
:func:`margin_test` is the thesis' own test of table 5.2.

A finding of several sub-claims (per object, per task) is judged by :func:`combine`: *held* when
every sub-claim holds at one-sided 5 % (an intersection-union test, which needs no correction);
*not held* when Holm's step-down correction across the sub-claims still rejects at least one of
them at family-wise 5 % (so ten borderline failures do not add up to a false "not held"); else
inconclusive. A sub-claim may carry the thesis' own effect (``effect``, the thesis' A - B): an
undecided finding whose every sub-claim that does not hold is undecided on its own, with a thesis
effect beyond the claim's threshold, bounds that do not exclude it, and a minimal detectable
difference more than twice that effect's distance from the threshold, is **underpowered**: the data
could not have detected what the thesis reports. "Underpowered" replaces only "inconclusive", never
"held" or "not held".

Examples
--------
>>> e = Estimate.of([0.8, 0.82, 0.78, 0.81, 0.79], test_fraction=0.2)
>>> round(e.mean, 3), e.n
(0.8, 5)
>>> greater(Estimate.of([0.9] * 5 + [0.92], test_fraction=0.2), e).verdict
'held'
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

HELD, NOT_HELD, INCONCLUSIVE, UNDERPOWERED = "held", "not held", "inconclusive", "underpowered"
ONE_SIDED = 0.95


@dataclass(frozen=True)
class Estimate:
    """A mean score with its corrected standard error over ``n`` resampled units."""

    mean: float
    se: float
    n: int

    @classmethod
    def of(cls, scores, *, test_fraction: float) -> Estimate:
        v = np.asarray([s for s in scores if s is not None and np.isfinite(s)], float)
        if not len(v):
            return cls(float("nan"), float("nan"), 0)
        ratio = test_fraction / (1 - test_fraction) if len(v) > 1 else 0.0
        var = v.var(ddof=1) if len(v) > 1 else 0.0
        return cls(float(v.mean()), float(np.sqrt((1 / len(v) + ratio) * var)), int(len(v)))

    def interval(self, level: float = 0.95) -> tuple[float, float]:
        half = _t(level, self.n) * self.se
        return self.mean - half, self.mean + half

    def text(self) -> str:
        """``mean [low, high]``; the interval is shown clipped to [0, 1], where every score here lives."""
        low, high = np.clip(self.interval(), 0.0, 1.0)
        return f"{self.mean:.3f} [{low:.3f}, {high:.3f}]"


@dataclass(frozen=True)
class Comparison:
    """A - B with its one-sided bounds and the verdict of the claim it was asked about."""

    claim: str
    diff: float
    se: float
    df: int
    low: float  # one-sided 95 % lower bound of A - B
    high: float  # one-sided 95 % upper bound
    verdict: str
    threshold: float = 0.0  # the claim is A - B > threshold (0, or -delta for "at least as good")
    p_against: float = float("nan")  # one-sided p of "A - B >= threshold": small when the claim fails
    p_for: float = float("nan")  # one-sided p of "A - B <= threshold": small when the claim holds
    effect: float | None = None  # the thesis' own A - B, where it gives one
    grasps: int | None = None  # the dataset size behind the test (for :meth:`grasps_needed`)

    def mdd(self, power: float = 0.8) -> float:
        """The minimal detectable difference: how far above the threshold the true A - B must lie for
        this test, at this standard error and df, to call the claim held with probability ``power``
        ((t_0.95 + t_power) x se, the usual normal-approximation power bound with t quantiles)."""
        df = max(self.df, 1)
        return float((stats.t.ppf(ONE_SIDED, df) + stats.t.ppf(power, df)) * self.se)

    def room(self) -> float | None:
        """How far the thesis' effect lies beyond the claim's threshold (what a test must detect)."""
        return None if self.effect is None else self.effect - self.threshold

    def underpowered(self, power: float = 0.8) -> bool:
        """Undecided, its detectable difference more than twice the thesis' effect beyond the threshold (the
        power at the thesis' effect is then below about a third), and the data do not already exclude that
        effect (its upper bound is not below it). Never where the thesis' own effect fails the claim."""
        room = self.room()
        if self.verdict != INCONCLUSIVE or room is None or room <= 0 or not np.isfinite(self.se):
            return False
        return self.high >= self.effect and self.mdd(power) > 2 * room

    def grasps_needed(self, power: float = 0.8) -> float | None:
        """The dataset size that would bring the detectable difference under the thesis' effect, from the
        measured variance, for a test on splits of one dataset (``grasps`` set): its standard error shrinks
        as one over the root of the grasps, the fractions of the splits kept. A test between objects or
        groups (``grasps`` None) shrinks with more objects, not grasps: no number."""
        room = self.room()
        if room is None or room <= 0 or self.grasps is None:
            return None
        return self.grasps * max(1.0, (self.mdd(power) / room) ** 2)

    def text(self) -> str:
        bounds = f"one-sided 95 % bounds {self.low:+.3f} / {self.high:+.3f}, df {self.df}"
        power = f"detectable at 80 % power: {self.mdd():.3f}"
        if not np.isfinite(self.se):
            power = "nothing to test"
        elif self.effect is None:
            power += "; the thesis gives no effect"
        else:
            power += f"; the thesis' effect {self.effect:+.3f}"
            if self.verdict == INCONCLUSIVE and self.high < self.effect:
                power += ", above the upper bound: the data exclude it"
            elif self.underpowered():
                need = self.grasps_needed()
                power += (
                    ", underpowered (no grasp count: this design's spread does not shrink with more grasps alone)"
                    if need is None
                    else f", underpowered: about {need:,.0f} grasps (now {self.grasps:,}) would detect it"
                )
        return f"{self.claim}: Δ = {self.diff:+.3f} ({bounds}; {power})"


def _t(level: float, n: int) -> float:
    return float(stats.t.ppf(1 - (1 - level) / 2, df=max(n - 1, 1)))


def _bounds(diff: float, se: float, df: int) -> tuple[float, float]:
    q = float(stats.t.ppf(ONE_SIDED, df=max(df, 1)))
    return diff - q * se, diff + q * se


def _difference(a: Estimate | np.ndarray, b: Estimate | np.ndarray, test_fraction: float | None):
    if isinstance(a, Estimate):  # unpaired: different episodes, the corrected variances add
        return a.mean - b.mean, float(np.hypot(a.se, b.se)), min(a.n, b.n) - 1
    d = Estimate.of(np.asarray(a, float) - np.asarray(b, float), test_fraction=test_fraction)
    return d.mean, d.se, d.n - 1


def _compare(diff: float, se: float, df: int, threshold: float, claim: str) -> Comparison:
    low, high = _bounds(diff, se, df)
    verdict = HELD if low > threshold else NOT_HELD if high < threshold else INCONCLUSIVE
    if se > 0:
        t = stats.t.cdf((diff - threshold) / se, df=max(df, 1))
        p_for, p_against = float(1 - t), float(t)
    else:  # no spread: the difference is what it is
        p_for, p_against = (0.0, 1.0) if diff > threshold else (1.0, 0.0) if diff < threshold else (1.0, 1.0)
    return Comparison(claim, diff, se, df, low, high, verdict, threshold, p_against, p_for)


def from_standard_error(diff: float, se: float, df: int, *, threshold: float = 0.0, claim: str = "A > B") -> Comparison:
    """A claim "A - B > threshold" from an estimate and its standard error found elsewhere (a bootstrap,
    a binomial), judged by the same one-sided bounds."""
    return _compare(float(diff), float(se), int(df), float(threshold), claim)


def proportion_above(k: int, n: int, rate: float, *, claim: str) -> Comparison:
    """Is the share k / n above ``rate``? Exact binomial p-values (scipy's ``binomtest``) and one-sided
    95 % Clopper-Pearson bounds; the standard error (for the detectable difference) is the binomial one
    at ``rate``, so that difference is a normal approximation (the exact test's, in steps of 1 / n, can
    be larger at small n). No trials: inconclusive, with nothing to detect."""
    if n == 0:
        return Comparison(
            claim, float("nan"), float("inf"), 0, float("-inf"), float("inf"), INCONCLUSIVE, 0.0, 1.0, 1.0
        )
    up, down = stats.binomtest(k, n, rate, alternative="greater"), stats.binomtest(k, n, rate, alternative="less")
    low = up.proportion_ci(ONE_SIDED).low - rate
    high = down.proportion_ci(ONE_SIDED).high - rate
    verdict = HELD if low > 0 else NOT_HELD if high < 0 else INCONCLUSIVE
    se = float(np.sqrt(rate * (1 - rate) / n))
    return Comparison(claim, k / n - rate, se, n - 1, low, high, verdict, 0.0, float(down.pvalue), float(up.pvalue))


def greater(a, b, *, test_fraction: float | None = None, claim: str = "A > B") -> Comparison:
    """Is A better than B? ``a``/``b``: two :class:`Estimate` (unpaired) or per-unit scores on the same splits."""
    return _compare(*_difference(a, b, test_fraction), 0.0, claim)


def at_least(a, b, *, delta: float = 0.02, test_fraction: float | None = None, claim: str = "A >= B") -> Comparison:
    """Is A at least as good as B, within the margin ``delta`` (non-inferiority: A - B > -delta)?"""
    return _compare(*_difference(a, b, test_fraction), -delta, claim)


def holm(pvalues, alpha: float = 1 - ONE_SIDED) -> np.ndarray:
    """Holm's step-down rejections at family-wise level ``alpha``: the i-th smallest of m p-values is
    rejected while every smaller one was and it is at most alpha / (m - i).

    Written out (four lines) rather than called from statsmodels' ``multipletests``, whose Holm branch
    runs ``gc.collect()`` on every call: 0.15 s each in a process holding the reproduction's records,
    5.3 s of the thesis page's 34 s rebuild. The same rejections as statsmodels' on random families
    (tests/graspbench/harness/test_statistics.py), but for a NaN p-value, which this never rejects
    (statsmodels rejects it once every smaller one is)."""
    p = np.asarray(list(pvalues), float)
    order = np.argsort(p, kind="stable")
    passed = p[order] <= alpha / np.arange(len(p), 0, -1)
    reject = np.zeros(len(p), bool)
    reject[order] = np.cumprod(passed).astype(bool)  # step-down: stop at the first p that fails
    return reject


def combine(comparisons) -> str:
    """One verdict from a finding's sub-claims (per object, per task; see the module docstring):
    held if every one holds, not held if Holm across them rejects at least one, underpowered if every
    one that does not hold is :meth:`Comparison.underpowered`, else inconclusive.

    A borderline loss (p 0.038) fails one claim, but not a family of ten:

    >>> edge = greater(Estimate(-0.02, 0.011, 50), Estimate(0.0, 0.0, 50))
    >>> edge.verdict, round(edge.p_against, 3), combine([edge]), combine([edge] * 10)
    ('not held', 0.038, 'not held', 'inconclusive')
    """
    comparisons = list(comparisons)
    if not all(isinstance(c, Comparison) for c in comparisons):
        raise TypeError("combine takes the Comparison of every sub-claim (its p-values are corrected together)")
    if comparisons and all(c.verdict == HELD for c in comparisons):
        return HELD
    if holm(c.p_against for c in comparisons).any():
        return NOT_HELD
    rest = [c for c in comparisons if c.verdict != HELD]  # none of them fails on its own either
    if rest and all(c.underpowered() for c in rest):
        return UNDERPOWERED
    return INCONCLUSIVE


def wilson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a proportion k / n."""
    if n == 0:
        return float("nan"), float("nan")
    z = float(stats.norm.ppf(1 - (1 - level) / 2))
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(centre - half), float(centre + half)


def margin_test(full: np.ndarray, partial: np.ndarray, margin: float = 0.07) -> dict:
    """The thesis' one-sided Welch t-test of mean(full) - margin > mean(partial) at 0.05 (table 5.2)."""
    full, partial = np.asarray(full, float), np.asarray(partial, float)
    if np.ptp(full) == 0 and np.ptp(partial) == 0:  # no spread at all (tiny sets): the t statistic is undefined
        holds = bool(full[0] - margin > partial[0])
        return {"t": float("inf") if holds else float("-inf"), "p": 0.0 if holds else 1.0, "accepted": holds}
    with warnings.catch_warnings():  # one constant sample warns about precision; Welch's test still holds
        warnings.filterwarnings("ignore", "Precision loss occurred", RuntimeWarning)
        t = stats.ttest_ind(full - margin, partial, alternative="greater", equal_var=False)
    return {"t": float(t.statistic), "p": float(t.pvalue), "accepted": bool(t.pvalue < 0.05)}
