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


def federated_round(
    strategy: Strategy,
    model: GraspModel,
    groups: Sequence[Sequence[Robot]],
    states: Sequence[State],
    server: Server,
    round_idx: int,
    hooks: Sequence[RoundHook] = (),
    cohort: bool = True,
) -> tuple[list[State], float, int, int, dict]:
    """One communication round of one or more independent federations (FOGL's Step-2 clusters
    run side by side; everywhere else there is one group).

    Every robot trains its group's global model locally (E epochs, all robots in one cohort), the
    hooks see each group's updates, and the strategy aggregates them into the group's next model.

    Returns:
        the groups' new models, the robots' mean local loss, bytes sent down and up, and the
        hooks' per-round extras.
    """
    robots = [r for g in groups for r in g]
    updates = train_robots(model, robots, [s for g, s in zip(groups, states) for _ in g], round_idx, strategy.prox_mu, cohort)
    mean_loss = sum(u.mean_loss for u in updates) / len(updates)
    new_states, down, up, extra, offset = [], 0, 0, {}, 0
    for group, state in zip(groups, states):
        mine = updates[offset : offset + len(group)]
        offset += len(group)
        for hook in hooks:
            mine = hook.before_aggregate(round_idx, state, mine)
        down += state_bytes(state) * len(group)
        up += sum(state_bytes(u.state) for u in mine)
        for hook in hooks:
            d, u = hook.communication()
            down, up = down + d, up + u
            extra.update(hook.round_extra())
        new_states.append(strategy.aggregate(state, mine, server, round_idx))
    return new_states, mean_loss, down, up, extra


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

    Each round is :func:`federated_round`; the global model's test accuracy is recorded every
    ``evaluate_every`` rounds and at the last round (``0``: never). ``round_offset`` numbers the
    rounds (and seeds the robots) after an earlier run. ``cohort`` lets the simulator train all
    robots in one stacked network (same results, see :mod:`fogl.federated.cohort`).
    """
    state = start_state
    history: list[RoundRecord] = []
    steps = range(rounds)
    for t in progress(steps) if progress else steps:
        round_idx = round_offset + t
        (state,), mean_loss, down, up, extra = federated_round(strategy, model, [robots], [state], server, round_idx, hooks, cohort)
        last = t == rounds - 1 or any(h.finished for h in hooks)
        evaluate = evaluate_every > 0 and (last or (t + 1) % evaluate_every == 0)
        acc = accuracy(model, state, test) if evaluate else None
        history.append(RoundRecord(round_idx, acc, mean_loss, down, up, extra))
        if any(h.finished for h in hooks):
            break
    return FederationResult(state, history)
