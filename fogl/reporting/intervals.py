"""Means over seeds with 95% confidence intervals, and the verdict an interval gives on a claim.

An entry of a table is the mean of one cell over the seeds; a claim is a statistic computed per
seed from that seed's table (so every comparison in it is paired: the same partition, start
model and test images), then averaged. The interval is Student's t on the per-seed values:
``mean +- t_{0.975, n-1} * s / sqrt(n)``, ``s`` the sample standard deviation. With one seed
there is no interval (``half_width`` is NaN) and no claim is decided.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from scipy import stats

LEVEL = 0.95
HOLDS, CONTRADICTED, INCONCLUSIVE = "holds", "contradicted", "inconclusive"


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

    def text(self, sep: str = " ± ") -> str:
        """``"52.10 ± 3.20"``; the mean alone with one value; ``"-"`` with none."""
        if self.n == 0 or math.isnan(self.mean):
            return "-"
        if math.isnan(self.half_width):
            return f"{self.mean:.2f}"
        return f"{self.mean:.2f}{sep}{self.half_width:.2f}"


def mean_ci(values: Iterable[float], level: float = LEVEL) -> Interval:
    """Mean and t-interval half-width of the finite ``values``."""
    xs = [float(x) for x in values if x is not None and math.isfinite(x)]
    n = len(xs)
    if n == 0:
        return Interval(math.nan, math.nan, 0)
    mean = sum(xs) / n
    if n == 1:
        return Interval(mean, math.nan, 1)
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1))
    return Interval(mean, float(stats.t.ppf(0.5 + level / 2, n - 1)) * sd / math.sqrt(n), n)


@dataclass(frozen=True)
class Above:
    """The claim: the statistic exceeds ``threshold``."""

    threshold: float = 0.0

    def verdict(self, iv: Interval) -> str:
        if math.isnan(iv.half_width):
            return INCONCLUSIVE
        if iv.low > self.threshold:
            return HOLDS
        return CONTRADICTED if iv.high < self.threshold else INCONCLUSIVE

    def holds_at(self, x: float) -> bool:
        return x > self.threshold

    def describe(self) -> str:
        return f"> {self.threshold:g}"


@dataclass(frozen=True)
class Within:
    """The claim: the statistic lies within ``+-tolerance`` (an equivalence claim: it holds only
    when the whole interval does)."""

    tolerance: float

    def verdict(self, iv: Interval) -> str:
        if math.isnan(iv.half_width):
            return INCONCLUSIVE
        if -self.tolerance <= iv.low and iv.high <= self.tolerance:
            return HOLDS
        outside = iv.low > self.tolerance or iv.high < -self.tolerance
        return CONTRADICTED if outside else INCONCLUSIVE

    def holds_at(self, x: float) -> bool:
        return abs(x) <= self.tolerance

    def describe(self) -> str:
        return f"within ±{self.tolerance:g}"
