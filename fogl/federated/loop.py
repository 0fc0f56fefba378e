"""The one round loop every federated algorithm (and FOGL's two steps) runs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from .algorithms import Strategy
from .cohort import train_robots
from .environment import Environment, Schedule
from .evaluation import accuracy
from .messages import LocalUpdate, State, state_bytes
from .robot import Robot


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

    def before_aggregate(
        self, round_idx: int, global_state: State, updates: list[LocalUpdate]
    ) -> list[LocalUpdate]:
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
    env: Environment,
    groups: Sequence[Sequence[Robot]],
    states: Sequence[State],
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
    starts = [s for g, s in zip(groups, states) for _ in g]
    updates = train_robots(env.model, robots, starts, round_idx, strategy.prox_mu, cohort)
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
        new_states.append(strategy.aggregate(state, mine, env.server, round_idx))
    return new_states, mean_loss, down, up, extra


def run_rounds(
    strategy: Strategy,
    env: Environment,
    start_state: State,
    schedule: Schedule,
    hooks: Sequence[RoundHook] = (),
    progress=None,
    cohort: bool = True,
) -> FederationResult:
    """Run ``schedule.rounds`` communication rounds of ``strategy`` over ``env.robots``.

    Each round is :func:`federated_round`; the global model's test accuracy is recorded where
    ``schedule`` says. A hook that reports ``finished`` ends the run early (FOGL's Step 1).
    ``cohort`` lets the simulator train all robots in one stacked network (same results, see
    :mod:`fogl.federated.cohort`).
    """
    state = start_state
    history: list[RoundRecord] = []
    steps = range(schedule.rounds)
    for t in progress(steps) if progress else steps:
        (state,), mean_loss, down, up, extra = federated_round(
            strategy, env, [env.robots], [state], t, hooks, cohort
        )
        stopping = any(h.finished for h in hooks)
        acc = accuracy(env.model, state, env.test) if schedule.evaluates(t, stopping) else None
        history.append(RoundRecord(t, acc, mean_loss, down, up, extra))
        if stopping:
            break
    return FederationResult(state, history)
