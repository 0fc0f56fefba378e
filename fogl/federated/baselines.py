"""Oracle (central training on the union of the robots' training data) and Ensemble (each robot
alone, predictions averaged), on the same budget of R rounds x E epochs as the federated runs."""

from __future__ import annotations

import numpy as np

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
    """Each robot trains alone for ``R * E`` epochs (its optimiser kept); the ensemble
    averages the robots' raw outputs. Returns the robots' final states and the history."""
    model, robots = env.model, env.robots
    states = [start_state] * len(robots)
    opt_states: list = [None] * len(robots)
    history = []
    steps = range(schedule.rounds)
    for t in progress(steps) if progress else steps:
        losses = []
        for k, robot in enumerate(robots):
            result = local_train(
                model,
                states[k],
                robot.train_data,
                robot.cfg,
                robot.rng(t),
                optimizer_state=opt_states[k],
                round_idx=t,
            )
            states[k], opt_states[k] = result.state, result.optimizer_state
            losses.append(result.mean_loss)
        acc = ensemble_accuracy(model, states, env.test) if schedule.evaluates(t) else None
        history.append(RoundRecord(t, acc, float(np.mean(losses)), 0, 0))
    return states, history
