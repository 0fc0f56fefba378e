"""Known answers and invariants for the mean-shift bandwidth, the clustering and Step 1's
stopping rule."""

import numpy as np
import pytest

from fogl.method import canonical_labels
from fogl.method.clustering import (
    choose_bandwidth,
    mean_shift_labels,
    neighbour_bandwidth,
    noise_distance,
)
from fogl.method.fogl import StabilityRule, slot_labels


def test_neighbour_bandwidth_by_hand():
    # 1-D points 0, 1, 3, 6: distances to the others (sorted) are
    # 0: 1 3 6 | 1: 1 2 5 | 3: 2 3 3 | 6: 3 5 6
    x = np.array([[0.0], [1.0], [3.0], [6.0]])
    # quantile 0.3: int(1.2) - 1 = 0 real neighbours, raised to 1: the nearest, 1 1 2 3
    assert neighbour_bandwidth(x, 0.3) == pytest.approx(7 / 4)
    # quantile 0.75: int(3) - 1 = 2: the 2nd nearest, 3 2 3 5
    assert neighbour_bandwidth(x, 0.75) == pytest.approx(13 / 4)
    # quantile 1.0: the farthest other point, 6 5 3 6
    assert neighbour_bandwidth(x, 1.0) == pytest.approx(20 / 4)
    # scikit-learn's count at 20 points and quantile 0.3: 6 with the point itself, 5 without
    line = np.arange(20.0)[:, None]
    expected = np.mean([sorted(abs(line[:, 0] - p))[5] for p in line[:, 0]])
    assert neighbour_bandwidth(line, 0.3) == pytest.approx(expected)
    # two points or one: no scale of their own
    assert neighbour_bandwidth(np.array([[0.0, 0.0], [3.0, 4.0]]), 0.3) == 0.0
    assert neighbour_bandwidth(np.array([[2.0]]), 0.3) == 0.0


def test_noise_distance_by_hand():
    # one column at p = 0.5 on 4 images: 100 sqrt(0.25 / 4) = 25 points
    assert noise_distance(np.array([[0.0], [100.0]]), [4]) == pytest.approx(25.0)
    # two columns (p = 0.5 on 4 images, p = 0.2 on 16): 100 sqrt(0.0625 + 0.01)
    x = np.array([[50.0, 10.0], [50.0, 30.0]])
    assert noise_distance(x, [4, 16]) == pytest.approx(100 * np.sqrt(0.0725))
    # a column everyone gets right (or wrong) carries no noise
    assert noise_distance(np.array([[100.0, 0.0], [100.0, 0.0]]), [3, 3]) == 0.0
    with pytest.raises(ValueError, match="one size >= 1 per feature column"):
        noise_distance(x, [4])
    with pytest.raises(ValueError, match="one size >= 1 per feature column"):
        noise_distance(x, [4, 0])


def test_a_given_bandwidth_is_used_as_it_is():
    x = np.array([[0.0], [100.0]])
    assert choose_bandwidth(x, [4], 7.5, 0.3, 1.0) == 7.5
    assert choose_bandwidth(x, [4], None, 0.3, 0.0) == 0.0
    assert choose_bandwidth(x, [4], None, 0.3, 1.0) == pytest.approx(25.0)  # the noise alone
    assert choose_bandwidth(x, [4], None, 0.3, 2.0) == pytest.approx(50.0)
    assert choose_bandwidth(np.array([[50.0], [51.0]]), [4], None, 0.3, 2.0) == pytest.approx(
        50, abs=0.01
    )


def alike_robots(n, rng, sizes=(4,) * 20, p=0.6):
    """Rows of M for n robots whose models are statistically identical: each entry a binomial
    accuracy on that column's validation images."""
    sizes = np.asarray(sizes)
    return 100.0 * rng.binomial(sizes, p, (n, len(sizes))) / sizes


@pytest.mark.parametrize("n", range(2, 21))
def test_bandwidth_never_collapses_and_alike_robots_stay_together(n):
    rng = np.random.default_rng(n)
    sizes = rng.integers(1, 8, 20)
    x = alike_robots(n, rng, sizes)
    bw = choose_bandwidth(x, sizes, None, 0.3, 2.0)
    assert bw >= 2.0 * noise_distance(x, sizes) > 0
    # robots that differ by noise alone are one cluster
    assert list(mean_shift_labels(x, bw)) == [0] * n


@pytest.mark.parametrize("n", range(2, 21))
def test_equal_rows_are_one_cluster(n):
    for value in (0.0, 50.0, 100.0):
        x = np.full((n, 20), value)
        bw = choose_bandwidth(x, [4] * 20, None, 0.3, 2.0)
        assert list(mean_shift_labels(x, bw)) == [0] * n


@pytest.mark.parametrize("n", range(2, 21))
def test_two_groups_far_above_the_noise_are_found(n):
    # half the robots good on the first ten validation sets, half on the other ten
    rng = np.random.default_rng(100 + n)
    p = np.where(np.arange(20) < 10, 0.9, 0.1)
    rows = np.stack([p if k < (n + 1) // 2 else 1 - p for k in range(n)])
    x = 100.0 * rng.binomial(4, rows) / 4
    labels = canonical_labels(mean_shift_labels(x, choose_bandwidth(x, [4] * 20, None, 0.3, 2.0)))
    assert labels == (0,) * ((n + 1) // 2) + (1,) * (n // 2)


def test_stopping_rule_counts_every_round_not_a_run():
    a, b = (0, 0, 1), (0, 1, 1)
    rule = StabilityRule(gamma=3, max_rounds=10)
    # a is seen for the 4th time (more than gamma = 3) in round 6, never twice in a row
    assert [rule.observe(x) for x in [a, b, a, b, a, a]] == [False] * 5 + [True]
    assert rule.fired
    steady = StabilityRule(gamma=3, max_rounds=10)
    assert [steady.observe(a) for _ in range(4)] == [False, False, False, True]
    capped = StabilityRule(gamma=3, max_rounds=3)
    assert [capped.observe(x) for x in [a, a, a]] == [False, False, True]
    assert not capped.fired  # three times is not more than three: the cap ended it
    once = StabilityRule(gamma=1, max_rounds=10)
    assert [once.observe(x) for x in [a, b, b]] == [False, False, True]
    with pytest.raises(ValueError, match="must be >= 1"):
        StabilityRule(gamma=0, max_rounds=3)


def test_an_eliminated_robots_slot_joins_its_replacements_cluster():
    # robots 0-4; 1 replaced by 3, 4 replaced by 1 (itself replaced: follow to 3), 2 by the
    # auxiliary rule (no replacement)
    labels = [0, -1, -1, 1, -1]
    assert slot_labels(labels, {1: 3, 4: 1, 2: -1}) == (0, 1, -1, 1, 1)
    # a cycle of replacements has no clustered robot behind it
    assert slot_labels([0, -1, -1], {1: 2, 2: 1}) == (0, -1, -1)
    # the same grouping under other label numbers is the same result
    assert slot_labels([5, 2, -1], {2: 0}) == slot_labels([1, 0, -1], {2: 0}) == (0, 1, 0)
