"""The one round loop every federated algorithm (and FOGL's two steps) runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ..models import GraspModel
from .algorithms import Strategy
from .data import GraspData
from .cohort import train_robots
from .evaluation import accuracy
from .messages import LocalUpdate, State, state_bytes
from .robot import Robot
from .server import Server


@dataclass
class RoundRecord:
    """What every round leaves behind (accuracy in percent on the test set, None when skipped)."""

    round: int
    accuracy: float | None
    mean_loss: float
    bytes_down: int
    bytes_up: int
    extra: dict = field(default_factory=dict)


@dataclass
class FederationResult:
    state: State
    history: list[RoundRecord]


class RoundHook:
    """Called between collecting the local updates and aggregating them (FOGL's Step 1 is one).

    ``before_aggregate`` may return modified updates (e.g. an eliminated robot's slot holding
    another robot's model); ``communication`` reports extra bytes it sent down and up this round;
    ``finished`` ends the loop early."""

    def before_aggregate(self, round_idx: int, global_state: State, updates: list[LocalUpdate]) -> list[LocalUpdate]:
        return updates

    def communication(self) -> tuple[int, int]:
        return 0, 0

    def round_extra(self) -> dict:
        return {}

    @property
    def finished(self) -> bool:
        return False


def run_rounds(
    strategy: Strategy,
    model: GraspModel,
    robots: Sequence[Robot],
    server: Server,
    start_state: State,
    rounds: int,
    test: GraspData,
    evaluate_every: int = 1,
    hooks: Sequence[RoundHook] = (),
    round_offset: int = 0,
    progress=None,
    cohort: bool = True,
) -> FederationResult:
    """Run ``rounds`` communication rounds of ``strategy`` over ``robots``.

    Each round: every robot trains the global model locally (E epochs), the hooks see the updates,
    the strategy aggregates them into the next global model, and the global model's test accuracy
    is recorded every ``evaluate_every`` rounds and at the last round (``0``: never). ``round_offset`` numbers the
    rounds (and seeds the robots) after an earlier run, e.g. Step 2 after Step 1. ``cohort``
    lets the simulator train all robots in one stacked network (same results, see
    :mod:`fogl.federated.cohort`).
    """
    state = start_state
    history: list[RoundRecord] = []
    steps = range(rounds)
    for t in progress(steps) if progress else steps:
        round_idx = round_offset + t
        updates = train_robots(model, robots, state, round_idx, strategy.prox_mu, cohort)
        mean_loss = sum(u.mean_loss for u in updates) / len(updates)
        for hook in hooks:
            updates = hook.before_aggregate(round_idx, state, updates)
        payload = state_bytes(state)
        down, up = payload * len(robots), sum(state_bytes(u.state) for u in updates)
        extra = {}
        for hook in hooks:
            d, u = hook.communication()
            down, up = down + d, up + u
            extra.update(hook.round_extra())
        state = strategy.aggregate(state, updates, server, round_idx)
        last = t == rounds - 1 or any(h.finished for h in hooks)
        evaluate = evaluate_every > 0 and (last or (t + 1) % evaluate_every == 0)
        acc = accuracy(model, state, test) if evaluate else None
        history.append(RoundRecord(round_idx, acc, mean_loss, down, up, extra))
        if any(h.finished for h in hooks):
            break
    return FederationResult(state, history)
