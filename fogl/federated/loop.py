"""The one round loop every federated algorithm (and FOGL's two steps) runs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from .algorithms import Strategy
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
) -> tuple[list[State], float, int, int, dict]:
    """One communication round of one or more independent federations (FOGL's Step-2 clusters
    run side by side; everywhere else there is one group).

    Every robot trains its group's global model locally (E epochs, through ``env.fleet``), the
    hooks see each group's updates, and the strategy aggregates them into the group's next model.
    The round goes on with the updates that arrived: a robot that did not answer is left out of
    its group's aggregation (its ids are the extras' ``missing``), and a group none of whose
    robots answered keeps its model.

    Returns:
        the groups' new models, the mean local loss of the robots that answered, bytes sent down
        and up, and the per-round extras.
    """
    robots = [r for g in groups for r in g]
    starts = [s for g, s in zip(groups, states) for _ in g]
    updates = env.fleet.train(env.model, robots, starts, round_idx, strategy.prox_mu)
    arrived = {u.robot: u for u in updates}
    mean_loss = sum(u.mean_loss for u in updates) / len(updates) if updates else float("nan")
    new_states, down, up, extra = [], 0, 0, {}
    missing = [r.id for r in robots if r.id not in arrived]
    if missing:
        extra["missing"] = missing
    for group, state in zip(groups, states):
        mine = [arrived[r.id] for r in group if r.id in arrived]
        down += state_bytes(state) * len(group)
        if not mine:
            new_states.append(state)
            continue
        for hook in hooks:
            mine = hook.before_aggregate(round_idx, state, mine)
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
) -> FederationResult:
    """Run ``schedule.rounds`` communication rounds of ``strategy`` over ``env.robots``.

    Each round is :func:`federated_round`; the global model's test accuracy is recorded where
    ``schedule`` says. A hook that reports ``finished`` ends the run early (FOGL's Step 1).
    """
    state = start_state
    history: list[RoundRecord] = []
    steps = range(schedule.rounds)
    for t in progress(steps) if progress else steps:
        (state,), mean_loss, down, up, extra = federated_round(
            strategy, env, [env.robots], [state], t, hooks
        )
        stopping = any(h.finished for h in hooks)
        acc = accuracy(env.model, state, env.test) if schedule.evaluates(t, stopping) else None
        history.append(RoundRecord(t, acc, mean_loss, down, up, extra))
        if stopping:
            break
    return FederationResult(state, history)
