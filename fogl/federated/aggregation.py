"""Server-side aggregation rules on plain state dicts.

BatchNorm running statistics are aggregated like weights (sample-weighted mean); the integer
``num_batches_tracked`` counters are averaged and rounded.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from .messages import State


def _weights(weights: Sequence[float]) -> np.ndarray:
    w = np.asarray(weights, dtype=np.float64)
    if len(w) == 0 or (w < 0).any() or w.sum() <= 0:
        raise ValueError(
            f"aggregation weights must be non-negative with a positive sum, got {w.tolist()}"
        )
    return w / w.sum()


def weighted_average(states: Sequence[State], weights: Sequence[float]) -> State:
    """FedAvg (McMahan et al. 2017): ``w = sum_i p_i w_i`` with ``p_i`` proportional to
    ``weights``."""
    p = _weights(weights)
    out = {}
    for key, ref in states[0].items():
        # a running float64 sum: memory stays at one model, whatever the number of robots
        total = torch.zeros(ref.shape, dtype=torch.float64, device=ref.device)
        for pi, s in zip(p, states):
            total.add_(s[key].double(), alpha=float(pi))
        out[key] = (
            total.round().to(ref.dtype) if not ref.is_floating_point() else total.to(ref.dtype)
        )
    return out


def normalized_average(
    global_state: State,
    states: Sequence[State],
    weights: Sequence[float],
    normalizers: Sequence[float],
    parameter_names: set[str],
) -> State:
    """FedNova (Wang et al., NeurIPS 2020, normalised averaging):
    ``w = w_g - tau_eff * sum_i p_i (w_g - w_i) / a_i`` with
    ``tau_eff = sum_i p_i a_i``. Buffers (BatchNorm statistics) are sample-weighted means."""
    p = _weights(weights)
    a = np.asarray(normalizers, dtype=np.float64)
    if (a <= 0).any():
        raise ValueError(f"FedNova normalizers must be positive, got {a.tolist()}")
    tau_eff = float(np.dot(p, a))
    out = weighted_average(states, weights)
    for key in parameter_names:
        g = global_state[key].double()
        direction = torch.zeros_like(g)
        for pi, ai, s in zip(p, a, states):
            direction.add_(g - s[key].double(), alpha=float(pi / ai))
        out[key] = (g - tau_eff * direction).to(global_state[key].dtype)
    return out
