from __future__ import annotations

from .fedavg import FedAvg


class FedDF(FedAvg):
    """FedDF, ensemble distillation for model fusion (Lin et al. 2020): the averaged model is
    distilled toward the clients' mean output on the server's unlabelled auxiliary set."""

    name = "feddf"

    def aggregate(self, global_state, updates, server, round_idx):
        averaged = super().aggregate(global_state, updates, server, round_idx)
        return server.distill(averaged, [u.state for u in updates], round_idx, labelled=False)
