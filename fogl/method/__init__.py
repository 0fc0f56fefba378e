"""FOGL (paper Section III): cross-evaluation, elimination (eq. (2)), mean-shift clustering,
Step 1 / Step 2, and the output ensemble of the cluster models."""

from .clustering import canonical_labels, mean_shift_labels
from .elimination import eliminate

__all__ = ["canonical_labels", "eliminate", "mean_shift_labels"]
