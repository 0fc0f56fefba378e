"""Means over seeds with 95% confidence intervals, and the tests that decide a claim.

An entry of a table is the mean of one cell over the seeds; a claim is a statistic computed per
seed from that seed's table (so every comparison in it is paired: the same partition, start
model and test images), then averaged. The interval is Student's t on the per-seed values:
``mean +- t_{0.975, n-1} * s / sqrt(n)``, ``s`` the sample standard deviation. With one seed
there is no interval (``half_width`` is NaN) and no claim is decided.

A claim's verdict comes from one-sided Student-t tests on the same per-seed values, at
``ALPHA = 0.05`` two-sided, that is 0.025 in each direction, so that it is the 95% interval's
verdict exactly: the interval lies wholly above a threshold when, and only when, the one-sided
p-value of "the statistic exceeds it" is below 0.025. A rule gives two p-values:

* ``p_holds``: the one-sided test that the claim holds (for :class:`Within`, the two one-sided
  tests of equivalence, TOST: the larger of their p-values);
* ``p_contradicted``: the one-sided test that the claim is false the other way.

A claim is decided when the smaller of them is below 0.025, i.e. when its two-sided p-value,
``min(1, 2 * min(p_holds, p_contradicted))``, is below ``ALPHA``; that p-value is also what the
Holm-Bonferroni step-down procedure (:func:`holm`) adjusts over a family of claims.

Values that are all the same (``s = 0``, or a spread no larger than float rounding) measure no
noise: they give no test and the verdict ``no spread measured``, never a decisive one.

Every function here also takes arrays (a leading axis of simulated draws, the seeds last), so a
simulation runs through the same code as the report.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import stats

LEVEL = 0.95
ALPHA = 1.0 - LEVEL  # two-sided: 0.025 in each direction, the 95% interval's
# a spread no larger than this fraction of the values' size is float rounding, not noise
SPREAD_TOL = 1e-9
HOLDS, CONTRADICTED, INCONCLUSIVE = "holds", "contradicted", "inconclusive"
NO_SPREAD = "no spread measured"
_CODES = {1: HOLDS, -1: CONTRADICTED, 0: INCONCLUSIVE}


@dataclass(frozen=True)
class Interval:
    mean: float
    half_width: float  # NaN with fewer than two values
    n: int

    @property
    def low(self) -> float:
        return self.mean - self.half_width

    @property
    def high(self) -> float:
        return self.mean + self.half_width

    @property
    def no_spread(self) -> bool:
        """Two or more values, all the same: a zero-width interval that measured no noise."""
        return self.n >= 2 and self.half_width <= SPREAD_TOL * max(1.0, abs(self.mean))

    def text(self, sep: str = " ± ") -> str:
        """``"52.10 ± 3.20"``; the mean alone with one value; ``"-"`` with none."""
        if self.n == 0 or math.isnan(self.mean):
            return "-"
        if math.isnan(self.half_width):
            return f"{self.mean:.2f}"
        return f"{self.mean:.2f}{sep}{self.half_width:.2f}"


def mean_ci(values: Iterable[float], level: float = LEVEL) -> Interval:
    """Mean and t-interval half-width of the finite ``values``: None and NaN are left out, and
    ``n`` counts what is left (a caller that must say why a value is missing, as the claims do,
    leaves it out itself before calling). The same interval as :meth:`Sample.interval`."""
    xs = [float(x) for x in values if x is not None and math.isfinite(x)]
    if not xs:
        return Interval(math.nan, math.nan, 0)
    return Sample.of(xs).interval(level)


# ----------------------------------------------------------------------------- tests


@dataclass(frozen=True)
class Sample:
    """Per-seed values summarised along their last axis: the mean, the sample standard
    deviation (NaN with fewer than two values), ``n``, and whether a spread was measured."""

    mean: np.ndarray | float
    sd: np.ndarray | float
    n: int
    spread: np.ndarray | bool

    @classmethod
    def of(cls, values) -> Sample:
        """``values``: finite numbers, the seeds on the last axis. A missing or NaN value must
        be left out (and said why) before: here it is an error, so ``n`` is never changed
        silently."""
        x = np.asarray(values, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError("a value is not finite: leave that seed out, and say why, first")
        n = x.shape[-1]
        if n == 0:
            nan = np.full(x.shape[:-1], np.nan)
            return cls(_scalar(nan), _scalar(nan), 0, _scalar(np.zeros(x.shape[:-1], bool)))
        mean = x.mean(axis=-1)
        sd = x.std(axis=-1, ddof=1) if n > 1 else np.full(x.shape[:-1], np.nan)
        scale = np.maximum(1.0, np.abs(x).max(axis=-1))
        spread = sd > SPREAD_TOL * scale  # False with one value (NaN compares False)
        return cls(_scalar(mean), _scalar(sd), n, _scalar(spread))

    @property
    def measured(self):
        """A test is possible: two or more values with a spread."""
        return np.logical_and(self.n >= 2, self.spread)

    @property
    def se(self):
        """The standard error of the mean; NaN where nothing was measured."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return _scalar(np.where(self.measured, self.sd / math.sqrt(max(self.n, 1)), np.nan))

    @property
    def no_spread(self):
        return _scalar(np.logical_and(self.n >= 2, np.logical_not(self.spread)))

    def interval(self, level: float = LEVEL) -> Interval:
        """The t-interval (scalar samples only)."""
        if self.n < 2:
            return Interval(float(self.mean), math.nan, self.n)
        hw = float(stats.t.ppf(0.5 + level / 2, self.n - 1)) * float(self.sd) / math.sqrt(self.n)
        return Interval(float(self.mean), hw, self.n)


def _scalar(x):
    x = np.asarray(x)
    return x.item() if x.ndim == 0 else x


def _t(x, df, tail: str):
    """P(T >= x) (``"upper"``) or P(T <= x) (``"lower"``) for Student's t with ``df``; NaN in,
    NaN out."""
    with np.errstate(invalid="ignore"):
        return stats.t.sf(x, df) if tail == "upper" else stats.t.cdf(x, df)


@dataclass(frozen=True)
class Above:
    """The claim: the statistic exceeds ``threshold``."""

    threshold: float = 0.0

    def p_values(self, s: Sample):
        """(p_holds, p_contradicted): the one-sided t-tests of "statistic > threshold" and of
        "statistic < threshold"; NaN where nothing was measured."""
        with np.errstate(invalid="ignore", divide="ignore"):
            t = (np.asarray(s.mean) - self.threshold) / np.asarray(s.se)
        df = max(s.n - 1, 1)
        return _scalar(_t(t, df, "upper")), _scalar(_t(t, df, "lower"))

    def verdict(self, iv: Interval) -> str:
        """The verdict of the 95% interval alone (the same as :func:`test`'s)."""
        if math.isnan(iv.half_width):
            return INCONCLUSIVE
        if iv.no_spread:
            return NO_SPREAD
        if iv.low > self.threshold:
            return HOLDS
        return CONTRADICTED if iv.high < self.threshold else INCONCLUSIVE

    def holds_at(self, x: float) -> bool:
        return x > self.threshold

    def describe(self) -> str:
        return f"> {self.threshold:g}"


@dataclass(frozen=True)
class Below:
    """The claim: the statistic is below ``threshold``."""

    threshold: float = 0.0

    def p_values(self, s: Sample):
        """(p_holds, p_contradicted): the one-sided t-tests of "statistic < threshold" and of
        "statistic > threshold"."""
        up, down = Above(self.threshold).p_values(s)
        return down, up

    def verdict(self, iv: Interval) -> str:
        v = Above(self.threshold).verdict(iv)
        return {HOLDS: CONTRADICTED, CONTRADICTED: HOLDS}.get(v, v)

    def holds_at(self, x: float) -> bool:
        return x < self.threshold

    def describe(self) -> str:
        return f"< {self.threshold:g}"


@dataclass(frozen=True)
class Within:
    """The claim: the statistic lies within ``+-tolerance`` (an equivalence claim: it holds only
    when the whole interval does)."""

    tolerance: float

    def p_values(self, s: Sample):
        """(p_holds, p_contradicted). Holds: TOST, the larger p-value of the one-sided tests
        "statistic > -tolerance" and "statistic < tolerance". Contradicted: the smaller p-value
        of "statistic > tolerance" and "statistic < -tolerance" (at most one of which can be
        near significance, so each keeps its 0.025)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            se = np.asarray(s.se)
            low = (np.asarray(s.mean) + self.tolerance) / se  # t against -tolerance
            high = (np.asarray(s.mean) - self.tolerance) / se  # t against +tolerance
        df = max(s.n - 1, 1)
        holds = np.maximum(_t(low, df, "upper"), _t(high, df, "lower"))
        contradicted = np.minimum(_t(high, df, "upper"), _t(low, df, "lower"))
        return _scalar(holds), _scalar(contradicted)

    def verdict(self, iv: Interval) -> str:
        if math.isnan(iv.half_width):
            return INCONCLUSIVE
        if iv.no_spread:
            return NO_SPREAD
        if -self.tolerance < iv.low and iv.high < self.tolerance:
            return HOLDS
        outside = iv.low > self.tolerance or iv.high < -self.tolerance
        return CONTRADICTED if outside else INCONCLUSIVE

    def holds_at(self, x: float) -> bool:
        return abs(x) <= self.tolerance

    def describe(self) -> str:
        return f"within ±{self.tolerance:g}"


Rule = Above | Below | Within


def two_sided(p_holds, p_contradicted):
    """The two-sided p-value of a claim: ``min(1, 2 * min(p_holds, p_contradicted))`` (NaN
    where nothing was measured)."""
    return _scalar(np.minimum(1.0, 2.0 * np.fmin(p_holds, p_contradicted)))


def decide(p, p_holds, p_contradicted, alpha: float = ALPHA):
    """Verdict codes: 1 holds, -1 contradicted, 0 undecided, from a two-sided p-value ``p``
    (the claim's own, or its Holm-adjusted one) below ``alpha``, in the direction of the
    smaller one-sided p-value. NaN decides nothing."""
    with np.errstate(invalid="ignore"):
        direction = np.where(np.asarray(p_holds) <= np.asarray(p_contradicted), 1, -1)
        return _scalar(np.where(np.asarray(p) < alpha, direction, 0))


def verdict_text(code: int, sample: Sample) -> str:
    """A verdict code as the report writes it: no spread reads as such, never as a decision."""
    if sample.no_spread:
        return NO_SPREAD
    return _CODES[int(code)]


def holm(p) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values of a family along the last axis (``m`` its length):
    the k-th smallest p-value times ``m - k + 1``, made non-decreasing, capped at 1. A claim is
    decided at family-wise level ``alpha`` when its adjusted p-value is below ``alpha``, which is
    Holm's step-down procedure: the k-th smallest p-value is compared with ``alpha / (m - k +
    1)`` until the first that fails. A NaN (a claim with nothing measured) counts as 1: it stays
    in ``m`` and is never decided."""
    p = np.where(np.isnan(np.asarray(p, dtype=float)), 1.0, np.asarray(p, dtype=float))
    m = p.shape[-1]
    order = np.argsort(p, axis=-1, kind="stable")
    ranked = np.take_along_axis(p, order, axis=-1)
    adjusted = np.maximum.accumulate(np.minimum(1.0, (m - np.arange(m)) * ranked), axis=-1)
    out = np.empty_like(adjusted)
    np.put_along_axis(out, order, adjusted, axis=-1)
    return out


def t_critical(alpha: float, n: int) -> float:
    """The two-sided critical t at level ``alpha`` with ``n - 1`` degrees of freedom (``alpha
    / 2`` in each tail); NaN with fewer than two values."""
    return float(stats.t.isf(alpha / 2, n - 1)) if n >= 2 else math.nan


def min_effect(sample: Sample, alpha: float = ALPHA):
    """The smallest distance from a claim's threshold that ``sample``'s spread and ``n`` can
    settle at two-sided level ``alpha``: ``t_crit * s / sqrt(n)`` (for :class:`Within`, the
    distance inside, or outside, each bound). NaN where nothing was measured."""
    return _scalar(t_critical(alpha, sample.n) * np.asarray(sample.se))


POWER = 0.8


def detectable_effect(sd: float, n: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """The smallest true effect (distance from a claim's threshold) that ``n`` paired values
    spreading with ``sd`` detect with probability ``power`` in the two-sided test at ``alpha``:
    ``(t_{1 - alpha/2} + t_{power}) * sd / sqrt(n)``, Student's t with ``n - 1`` degrees of
    freedom (the usual normal-approximation shift, with t quantiles). Not the 50 % point
    ``t_{1 - alpha/2} * sd / sqrt(n)`` that :func:`min_effect` gives. NaN with fewer than two
    values or no spread."""
    if n < 2 or not (math.isfinite(sd) and sd > 0):
        return math.nan
    return (t_critical(alpha, n) + float(stats.t.ppf(power, n - 1))) * sd / math.sqrt(n)


def detectable_margin(sd: float, n: int, alpha: float = ALPHA, power: float = POWER) -> float:
    """The smallest equivalence margin ``±d`` that ``n`` paired values spreading with ``sd``
    confirm (TOST at ``alpha``: the 95% interval inside ``±d``) with probability ``power`` when
    the true difference is 0: ``(t_{1 - alpha/2} + t_{(1 + power)/2}) * sd / sqrt(n)``: the
    interval misses one bound or the other with probability ``1 - power``, about half of it on
    each side. NaN with fewer than two values or no spread."""
    if n < 2 or not (math.isfinite(sd) and sd > 0):
        return math.nan
    return (t_critical(alpha, n) + float(stats.t.ppf((1 + power) / 2, n - 1))) * sd / math.sqrt(n)
