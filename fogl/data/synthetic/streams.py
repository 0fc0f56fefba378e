"""Random streams: every Cornell object instance and view, and every Jacquard object and scene,
draws from its own generator spawned from ``(seed, stream, index...)``, so images do not depend on
generation order (or on the number of worker processes)."""

from __future__ import annotations

import numpy as np

# Stream ids; each must stay distinct from the others.
CORNELL_LAYOUT, CORNELL_INSTANCE, CORNELL_VIEW, JACQUARD, CORNELL_HELDOUT_VIEW = 1, 2, 3, 4, 5


def stream(seed: int, *ids: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, *ids]))
