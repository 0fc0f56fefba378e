"""The cross elimination rule, paper eq. (2)."""

from __future__ import annotations

import numpy as np


def validate_matrix(M) -> np.ndarray:
    m = np.asarray(M, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise ValueError(f"the cross-evaluation matrix must be square (N, N), got shape {m.shape}")
    if not np.isfinite(m).all() or m.min() < 0 or m.max() > 100:
        raise ValueError(
            "the cross-evaluation matrix holds accuracies in percent: finite values in [0, 100]"
        )
    return m


def dominators(M, beta: float) -> dict[int, list[int]]:
    """For each robot j, the robots i whose model dominates j's by eq. (2):

    i) ``M[j, j] < M[i, j]`` and ``M[j, i] < M[i, i]``  (i's model beats j's on both validation
    sets)
    ii) ``beta < |M[j, j] - M[i, j]|``                  (by more than beta points on j's own set)

    with ``M[i, j] = P_{i -> j}``, the accuracy (%) of robot i's model on robot j's validation set.
    """
    m = validate_matrix(M)
    if beta < 0:
        raise ValueError(f"beta must be >= 0, got {beta}")
    n = len(m)
    out = {}
    for j in range(n):
        out[j] = [
            i
            for i in range(n)
            if i != j and m[j, j] < m[i, j] and m[j, i] < m[i, i] and beta < abs(m[j, j] - m[i, j])
        ]
    return out


def eliminate(M, beta: float) -> dict[int, int]:
    """Eliminated robot -> its replacement, by eq. (2).

    When several robots dominate j, the replacement is the one scoring best on j's validation set
    (largest ``M[i, j]``; ties go to the lowest index). A replacement may itself be eliminated:
    the rule compares pairs, and the slot of j then aggregates i's model all the same.

    Args:
        M: ``(N, N)`` accuracies in percent, ``M[i, j] = P_{i -> j}``.
        beta: elimination patience in percentage points (paper default 10).
    """
    m = validate_matrix(M)
    out = {}
    for j, doms in dominators(m, beta).items():
        if doms:
            out[j] = min(doms, key=lambda i: (-m[i, j], i))
    return out
