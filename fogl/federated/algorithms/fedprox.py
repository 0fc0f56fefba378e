from __future__ import annotations

from .fedavg import FedAvg


class FedProx(FedAvg):
    """FedProx (Li et al. 2020): FedAvg aggregation; robots minimise
    ``loss + mu / 2 * ||w - w_global||^2`` (their eq. (2))."""

    name = "fedprox"

    def __init__(self, mu: float):
        if mu < 0:
            raise ValueError(f"FedProx mu must be >= 0, got {mu}")
        self.prox_mu = mu
