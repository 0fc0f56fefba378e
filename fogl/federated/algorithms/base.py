from __future__ import annotations

from collections.abc import Sequence

from ..messages import LocalUpdate, State


class Strategy:
    """One federated algorithm. The round loop calls :meth:`aggregate` once per round; robots add
    FedProx's proximal term when :attr:`prox_mu` is positive."""

    name = "strategy"
    prox_mu = 0.0

    def aggregate(
        self, global_state: State, updates: Sequence[LocalUpdate], server, round_idx: int
    ) -> State:
        raise NotImplementedError
