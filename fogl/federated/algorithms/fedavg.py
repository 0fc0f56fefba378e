from __future__ import annotations

from ..aggregation import weighted_average
from .base import Strategy


class FedAvg(Strategy):
    """FedAvg (McMahan et al. 2017): sample-weighted mean of the local models."""

    name = "fedavg"

    def aggregate(self, global_state, updates, server, round_idx):
        return weighted_average([u.state for u in updates], [u.n_samples for u in updates])
