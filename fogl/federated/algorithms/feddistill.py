from __future__ import annotations

from .fedavg import FedAvg


class FedDistill(FedAvg):
    """FedDistill: the server fine-tunes the averaged model on its labelled auxiliary set with the
    ground-truth loss plus distillation toward the client ensemble's mean output."""

    name = "feddistill"

    def aggregate(self, global_state, updates, server, round_idx):
        averaged = super().aggregate(global_state, updates, server, round_idx)
        return server.distill(averaged, [u.state for u in updates], round_idx, labelled=True)
