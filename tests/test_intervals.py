"""Means over seeds with Student-t 95% intervals, and the verdicts they give (known answers); the
p-value tests behind the verdicts are in test_claims.py."""

import math

import numpy as np
import pytest

from fogl.reporting.intervals import (
    Above,
    Below,
    Interval,
    Sample,
    Within,
    decide,
    mean_ci,
    min_effect,
    two_sided,
)


def test_known_answers():
    iv = mean_ci([1.0, 2.0, 3.0])  # s = 1, t(0.975, 2) = 4.3026527297494
    assert iv.mean == 2.0 and iv.n == 3
    assert iv.half_width == pytest.approx(4.3026527297494 / math.sqrt(3), rel=1e-9)
    two = mean_ci([10.0, 12.0])  # s = sqrt(2), t(0.975, 1) = 12.7062047361747
    assert two.half_width == pytest.approx(12.7062047361747, rel=1e-9)
    assert mean_ci([4.0, 4.0, 4.0]).half_width == 0.0
    one = mean_ci([7.5])
    assert one.mean == 7.5 and math.isnan(one.half_width) and one.text() == "7.50"
    assert mean_ci([]).n == 0 and mean_ci([]).text() == "-"
    assert mean_ci([1.0, None, float("nan"), 3.0]).n == 2  # missing values left out
    assert Interval(52.333, 6.25, 3).text() == "52.33 ± 6.25"


def test_coverage_is_95_percent():
    rng = np.random.default_rng(0)
    draws = rng.normal(3.0, 2.0, size=(4000, 3))
    covered = [abs(mean_ci(d).mean - 3.0) <= mean_ci(d).half_width for d in draws]
    assert np.mean(covered) == pytest.approx(0.95, abs=0.012)


def test_above_verdicts():
    rule = Above(0.0)
    assert rule.verdict(Interval(5.0, 2.0, 3)) == "holds"
    assert rule.verdict(Interval(-5.0, 2.0, 3)) == "contradicted"
    assert rule.verdict(Interval(1.0, 2.0, 3)) == "inconclusive"
    assert rule.verdict(Interval(0.0, 0.0, 3)) == "no spread measured"  # zero width
    assert rule.verdict(Interval(5.0, 0.0, 3)) == "no spread measured"  # never decisive
    assert rule.verdict(Interval(9.0, math.nan, 1)) == "inconclusive"  # one seed
    assert Above(50.0).verdict(Interval(60.0, 5.0, 3)) == "holds"
    assert Above(50.0).holds_at(50.1) and not Above(50.0).holds_at(50.0)
    below = Below(0.0)
    assert below.verdict(Interval(-5.0, 2.0, 3)) == "holds"
    assert below.verdict(Interval(5.0, 2.0, 3)) == "contradicted"
    assert below.holds_at(-0.1) and below.describe() == "< 0"


def test_within_is_an_equivalence_claim():
    rule = Within(2.0)
    assert rule.verdict(Interval(0.5, 1.0, 3)) == "holds"  # [-0.5, 1.5] inside [-2, 2]
    assert rule.verdict(Interval(0.5, 3.0, 3)) == "inconclusive"  # too wide to tell
    assert rule.verdict(Interval(5.0, 1.0, 3)) == "contradicted"
    assert rule.verdict(Interval(-5.0, 1.0, 3)) == "contradicted"
    assert rule.holds_at(-2.0) and not rule.holds_at(2.1)
    assert rule.verdict(Interval(0.0, 0.0, 3)) == "no spread measured"


def test_the_detectable_effect_is_found_with_about_80_percent_power():
    """At the effect it names, the two-sided 95% t-test decides "above 0" in about 80 % of
    simulated draws (the t-quantile shift approximates the noncentral t); at the 50 % point
    min_effect names, in about half."""
    from fogl.reporting.intervals import detectable_effect, detectable_margin

    rng = np.random.default_rng(7)
    for n in (5, 8):
        sd = 2.0
        d = detectable_effect(sd, n)
        x = rng.normal(d, sd, (20000, n))
        s = Sample.of(x)
        p_holds, p_contra = Above(0.0).p_values(s)
        power = np.mean(decide(two_sided(p_holds, p_contra), p_holds, p_contra) == 1)
        assert 0.76 < power < 0.84, (n, power)
        half = float(min_effect(Sample.of(rng.normal(0, sd, n))))  # its own draw's spread
        assert half < d
        # equivalence at the margin named: TOST holds in about 80 % of draws of a true 0
        m = detectable_margin(sd, n)
        x = rng.normal(0.0, sd, (20000, n))
        s = Sample.of(x)
        p_holds, p_contra = Within(m).p_values(s)
        eq = np.mean(decide(two_sided(p_holds, p_contra), p_holds, p_contra) == 1)
        assert 0.76 < eq < 0.84, (n, eq)
    assert math.isnan(detectable_effect(2.0, 1)) and math.isnan(detectable_margin(0.0, 5))
