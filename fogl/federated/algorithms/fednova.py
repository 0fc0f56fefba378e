from __future__ import annotations

from ..aggregation import normalized_average
from .base import Strategy


class FedNova(Strategy):
    """FedNova (Wang et al. 2020): normalised averaging
    ``w_g - tau_eff * sum_i p_i (w_g - w_i) / a_i``
    with momentum-corrected ``a_i`` reported by each robot and ``tau_eff = sum_i p_i a_i``."""

    name = "fednova"

    def aggregate(self, global_state, updates, server, round_idx):
        return normalized_average(
            global_state,
            [u.state for u in updates],
            [u.n_samples for u in updates],
            [u.normalizer for u in updates],
            server.parameter_names,
        )
