"""Known answers for eq. (2) and the canonical form of a clustering."""

import numpy as np
import pytest

from fogl.method import canonical_labels, eliminate
from fogl.method.elimination import dominators


def test_clear_domination():
    # robot 0's model: 80 on its own set, 70 on robot 1's; robot 1's model: 30 / 50 on (0, 1)
    M = [[80, 70], [30, 50]]
    # j = 1: M11 = 50 < M01 = 70, M10 = 30 < M00 = 80, |50 - 70| = 20 > 10 -> eliminated by 0
    assert eliminate(M, 10) == {1: 0}


def test_beta_at_the_boundary_is_not_enough():
    M = [[80, 60], [30, 50]]  # |M11 - M01| = 10 exactly
    assert eliminate(M, 10) == {}
    assert eliminate(M, 9.99) == {1: 0}


def test_both_conditions_are_needed():
    # 0 beats 1 on 1's set by 30 points, but 1's model is better on 0's own set: no elimination
    M = [[50, 80], [60, 50]]
    assert eliminate(M, 10) == {}
    # equal on 1's own set: condition i) is strict
    assert eliminate([[80, 50], [30, 50]], 0) == {}


def test_several_dominators_best_on_js_set_wins():
    M = np.array(
        [
            [90, 10, 60],
            [10, 90, 75],
            [20, 20, 40],
        ]
    )
    # both 0 and 1 dominate 2 (60 and 75 on robot 2's set); 1 scores best there
    assert dominators(M, 10)[2] == [0, 1]
    assert eliminate(M, 10) == {2: 1}


def test_ties_go_to_the_lowest_index():
    M = np.array([[90, 10, 70], [10, 90, 70], [20, 20, 40]])
    assert eliminate(M, 10) == {2: 0}


def test_nobody_is_eliminated_on_equal_models():
    assert eliminate(np.full((5, 5), 42.0), 0) == {}


def test_bad_matrices():
    with pytest.raises(ValueError, match="square"):
        eliminate(np.zeros((2, 3)), 10)
    with pytest.raises(ValueError, match=r"\[0, 100\]"):
        eliminate([[0.5, 120], [3, 4]], 10)
    with pytest.raises(ValueError, match="beta"):
        eliminate([[1, 2], [3, 4]], -1)


def test_canonical_labels():
    assert canonical_labels([2, 2, 0, -1, 1, 0]) == (0, 0, 1, -1, 2, 1)
    assert canonical_labels([5, 7, 5]) == canonical_labels([1, 0, 1])


def test_cluster_agreement_known_values():
    from fogl.method.fogl import cluster_agreement

    cats = ["bottle", "box", "cap", "pen"]  # home, home, office, office
    assert cluster_agreement([[0, 1], [2, 3]], cats) == {
        "ari_category": 0.0,
        "ari_home_office": 1.0,
    }
    perfect = cluster_agreement([[0], [1], [2], [3]], cats)
    assert perfect["ari_category"] == 1.0 and perfect["ari_home_office"] == 0.0
