"""Oracle (central training on the union of the robots' training data) and Ensemble (each robot
alone, predictions averaged), on the same budget of R rounds x E epochs as the federated runs."""

from __future__ import annotations

import numpy as np

from .cohort import train_robots
from .data import GraspData
from .environment import Environment, Schedule
from .evaluation import accuracy, ensemble_accuracy
from .loop import FederationResult, RoundRecord
from .messages import State
from .training import local_train

_STREAM_ORACLE = 303


def train_oracle(
    env: Environment, start_state: State, schedule: Schedule, progress=None
) -> FederationResult:
    """Central training for ``R * E`` epochs (one optimiser throughout), evaluated where
    ``schedule`` says (every ``evaluate_every * E`` epochs, so its curve lines up with the
    federated ones)."""
    model, robots = env.model, env.robots
    data = GraspData.concat([r.train_data for r in robots])
    cfg = robots[0].cfg
    state, opt_state, history = start_state, None, []
    steps = range(schedule.rounds)
    for t in progress(steps) if progress else steps:
        rng = np.random.default_rng(np.random.SeedSequence([env.seed, _STREAM_ORACLE, t]))
        result = local_train(model, state, data, cfg, rng, optimizer_state=opt_state, round_idx=t)
        state, opt_state = result.state, result.optimizer_state
        acc = accuracy(model, state, env.test) if schedule.evaluates(t) else None
        history.append(RoundRecord(t, acc, result.mean_loss, 0, 0))
    return FederationResult(state, history)


def train_ensemble(
    env: Environment, start_state: State, schedule: Schedule, progress=None
) -> tuple[list[State], list[RoundRecord]]:
    """Each robot trains alone for ``R * E`` epochs: FedAvg's rounds of local training with the
    averaging left out (each round from the robot's own model, its optimiser restarted as
    FedAvg's robots restart theirs), so Ensemble against FedAvg measures the averaging alone. The
    robots train stacked where they can (:func:`fogl.federated.cohort.train_robots`). The
    ensemble averages the robots' raw outputs. Returns the robots' final states and the
    history."""
    model, robots = env.model, env.robots
    states = [start_state] * len(robots)
    history = []
    steps = range(schedule.rounds)
    for t in progress(steps) if progress else steps:
        updates = train_robots(model, robots, states, t, prox_mu=0.0)
        states = [u.state for u in updates]
        acc = ensemble_accuracy(model, states, env.test) if schedule.evaluates(t) else None
        history.append(RoundRecord(t, acc, float(np.mean([u.mean_loss for u in updates])), 0, 0))
    return states, history
