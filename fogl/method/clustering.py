"""Mean-shift clustering of robots (scikit-learn) and a canonical form to compare clusterings."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.cluster import MeanShift, estimate_bandwidth


def canonical_labels(labels: Sequence[int]) -> tuple[int, ...]:
    """Relabel clusters by order of first appearance (noise / eliminated -1 kept), so that two
    clusterings that group the robots the same way compare equal."""
    mapping: dict[int, int] = {}
    out = []
    for label in labels:
        if label < 0:
            out.append(-1)
        else:
            out.append(mapping.setdefault(int(label), len(mapping)))
    return tuple(out)


def mean_shift_labels(
    features: np.ndarray, bandwidth: float | None, quantile: float, seed: int
) -> np.ndarray:
    """Mean-shift cluster labels for ``(n, d)`` features (one row per robot).

    Args:
        bandwidth: the kernel bandwidth in feature units (percentage points); ``None`` estimates it
            with ``sklearn.cluster.estimate_bandwidth(quantile=quantile)``.
    """
    x = np.asarray(features, dtype=np.float64)
    if len(x) == 1:
        return np.zeros(1, dtype=int)
    if bandwidth is None:
        bandwidth = float(estimate_bandwidth(x, quantile=quantile, random_state=seed))
    if bandwidth <= 0:  # all robots identical: one cluster
        return np.zeros(len(x), dtype=int)
    return MeanShift(bandwidth=bandwidth).fit(x).labels_.astype(int)
