"""Mean-shift clustering of robots (scikit-learn), its bandwidth, and a canonical form to compare
clusterings.

The bandwidth must not degenerate. scikit-learn's ``estimate_bandwidth`` counts a point as its own
nearest neighbour, so with few points it returns 0 (6 or fewer points at quantile 0.3: mean shift
then puts every robot in one cluster) or the distance to the single nearest point, which noise
alone sets (each robot its own cluster). Here the estimate looks at real neighbours only, and it
never falls below the distance that measurement noise alone puts between two robots: the
features are accuracies measured on small validation sets, and robots closer than their noise
cannot be told apart.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.cluster import MeanShift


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


def neighbour_bandwidth(features: np.ndarray, quantile: float) -> float:
    """Mean distance from each point to its ``k``-th nearest other point, with ``k`` the real
    neighbours of scikit-learn's estimate (``int(quantile * n)`` points, the point itself left
    out) but at least one. Two points give no scale but their own distance, which would always
    merge them: 0, so that the noise floor alone decides."""
    x = np.asarray(features, dtype=np.float64)
    n = len(x)
    if n < 3:
        return 0.0
    d = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))  # (n, n)
    others = np.sort(d + np.diag(np.full(n, np.inf)), axis=1)[:, : n - 1]  # self left out
    k = min(n - 1, max(1, int(quantile * n) - 1))
    return float(others[:, k - 1].mean())


def noise_distance(accuracy: np.ndarray, sizes: Sequence[int]) -> float:
    """Length of one robot's measurement-noise vector, in feature units (percentage points).

    Feature column ``c`` is an accuracy measured on ``sizes[c]`` images; its binomial standard
    error is ``100 sqrt(p (1 - p) / n)`` at the column's mean accuracy ``p`` over the robots. The
    noise of a whole row is the root sum of squares of its columns' errors.

    Args:
        accuracy: ``(robots, columns)`` features in percent.
        sizes: images behind each column (a validation set, or a chunk of the server set).
    """
    x = np.asarray(accuracy, dtype=np.float64)
    n = np.asarray(sizes, dtype=np.float64)
    if x.shape[1] != len(n) or (n < 1).any():
        raise ValueError(f"need one size >= 1 per feature column, got {len(n)} for {x.shape}")
    p = np.clip(x.mean(axis=0) / 100.0, 0.0, 1.0)
    return float(100.0 * np.sqrt((p * (1.0 - p) / n).sum()))


def choose_bandwidth(
    features: np.ndarray,
    sizes: Sequence[int],
    bandwidth: float | None,
    quantile: float,
    noise_floor: float,
) -> float:
    """The bandwidth clustering uses: ``bandwidth`` if given, else the neighbour estimate, and
    never below ``noise_floor`` times the features' :func:`noise_distance`."""
    if bandwidth is not None:
        return float(bandwidth)
    floor = noise_floor * noise_distance(features, sizes)
    return max(neighbour_bandwidth(features, quantile), floor)


def mean_shift_labels(features: np.ndarray, bandwidth: float) -> np.ndarray:
    """Mean-shift cluster labels for ``(n, d)`` features (one row per robot) at ``bandwidth``
    (feature units); a bandwidth of 0 (identical robots, no noise) is one cluster."""
    x = np.asarray(features, dtype=np.float64)
    if len(x) == 1 or bandwidth <= 0:
        return np.zeros(len(x), dtype=int)
    return MeanShift(bandwidth=bandwidth).fit(x).labels_.astype(int)
