"""Property tests for the splits and shards."""

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fogl.data.categories import ROBOT_CATEGORIES, load_category_map, recategorise
from fogl.data.partition import make_partition, round_half_up, shard_statistics
from fogl.errors import ConfigError

from .test_categories import real_object_names


def real_categories() -> list[str]:
    cats = recategorise(real_object_names(), load_category_map())
    return [cats[i].category for i in sorted(cats)]


CATEGORIES = real_categories()


def partition(r, seed=0, n_robots=20, categories=CATEGORIES):
    return make_partition(categories, n_robots, ROBOT_CATEGORIES, r, 0.2, 0.1, seed)


def all_assigned(p):
    return (
        p["test"]
        + p["auxiliary"]
        + p["unused"]
        + [i for robot in p["robots"] for i in robot["train"] + robot["validation"]]
    )


@given(
    st.sampled_from([0.0, 0.25, 0.5, 0.75, 1.0]) | st.floats(0, 1),
    st.integers(0, 2**16),
    st.integers(2, 20),
)
@settings(max_examples=40, deadline=None)
def test_every_image_assigned_exactly_once(r, seed, n_robots):
    p = partition(r, seed, n_robots)
    assigned = all_assigned(p)
    assert sorted(assigned) == list(range(len(CATEGORIES)))


@given(st.integers(0, 2**16))
@settings(max_examples=15, deadline=None)
def test_r1_each_robot_holds_only_its_category(seed):
    p = partition(1.0, seed)
    for robot in p["robots"]:
        assert {CATEGORIES[i] for i in robot["train"] + robot["validation"]} == {
            robot["dominant_category"]
        }


def test_r0_histograms_match_the_pool():
    # Over many seeds the mean per-robot histogram equals pool / n_robots, and each robot is within
    # a multinomial sampling tolerance of it.
    n = 20
    seeds = range(30)
    hist = np.zeros((len(seeds), n, len(ROBOT_CATEGORIES)))
    for s_i, seed in enumerate(seeds):
        p = partition(0.0, seed)
        pool = Counter(
            CATEGORIES[i] for robot in p["robots"] for i in robot["train"] + robot["validation"]
        )
        for k, robot in enumerate(p["robots"]):
            c = Counter(CATEGORIES[i] for i in robot["train"] + robot["validation"])
            hist[s_i, k] = [c.get(cat, 0) for cat in ROBOT_CATEGORIES]
        expected = np.array([pool[cat] for cat in ROBOT_CATEGORIES]) / n
        sizes = hist[s_i].sum(axis=1)
        assert sizes.max() - sizes.min() <= 1  # dealt evenly
        share = expected / expected.sum()
        sd = np.sqrt(sizes.mean() * share * (1 - share))
        assert (np.abs(hist[s_i] - expected) <= 5 * sd + 1).all()
    mean = hist.mean(axis=(0, 1))
    np.testing.assert_allclose(mean, expected, atol=0.25)


@pytest.mark.parametrize("r", [0.0, 0.25, 0.5, 0.75, 1.0])
def test_validation_is_ten_percent_per_robot(r):
    for robot in partition(r)["robots"]:
        n = len(robot["train"]) + len(robot["validation"])
        assert len(robot["validation"]) == max(1, round_half_up(0.1 * n))
        assert not set(robot["train"]) & set(robot["validation"])


@pytest.mark.parametrize("r", [0.25, 0.5, 0.75])
def test_dominant_share_follows_r(r):
    p = partition(r)
    pool = Counter(
        CATEGORIES[i] for robot in p["robots"] for i in robot["train"] + robot["validation"]
    )
    for robot in p["robots"]:
        own = sum(
            CATEGORIES[i] == robot["dominant_category"]
            for i in robot["train"] + robot["validation"]
        )
        assert own >= round_half_up(r * pool[robot["dominant_category"]])


def test_test_set_is_stratified_and_independent_of_r():
    p0, p1 = partition(0.0), partition(1.0)
    assert p0["test"] == p1["test"]
    counts = Counter(CATEGORIES[i] for i in p0["test"])
    totals = Counter(c for c in CATEGORIES if c in ROBOT_CATEGORIES)
    for c in ROBOT_CATEGORIES:
        assert counts[c] == round_half_up(0.2 * totals[c])


def test_others_go_to_the_server():
    p = partition(0.5)
    assert len(p["auxiliary"]) == 168
    assert {CATEGORIES[i] for i in p["auxiliary"]} == {"home_others", "office_others"}


def test_deterministic_and_seed_dependent():
    assert partition(0.5, seed=3) == partition(0.5, seed=3)
    assert partition(0.5, seed=3)["robots"] != partition(0.5, seed=4)["robots"]


def test_statistics_rows():
    stats = shard_statistics(partition(1.0), CATEGORIES)
    assert len(stats) == 20 and all(s["dominant_share"] == 1.0 for s in stats)


class TestBadParams:
    def test_r_out_of_range(self):
        with pytest.raises(ConfigError, match=r"r = 1.5 is outside \[0, 1\]"):
            partition(1.5)

    def test_more_robots_than_categories(self):
        with pytest.raises(
            ConfigError, match="partition.n_robots = 21 is more robots than the 20 categories"
        ):
            partition(0.5, n_robots=21)

    def test_robot_without_enough_images(self):
        with pytest.raises(ConfigError, match="robot 1 holds 1 image"):
            make_partition(["bottle"] * 10 + ["box"] * 1, 2, ROBOT_CATEGORIES, 1.0, 0.2, 0.1, 0)
