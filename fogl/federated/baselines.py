"""Oracle (central training on the union of the robots' training data) and Ensemble (each robot
alone, predictions averaged), on the same budget of R rounds x E epochs as the federated runs."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..models import GraspModel
from .data import GraspData
from .evaluation import accuracy, ensemble_accuracy
from .loop import FederationResult, RoundRecord
from .messages import State
from .robot import Robot
from .training import local_train

_STREAM_ORACLE = 303


def train_oracle(model: GraspModel, robots: Sequence[Robot], start_state: State, rounds: int, test: GraspData, seed: int, evaluate_every: int = 1, progress=None) -> FederationResult:
    """Central training for ``rounds * E`` epochs (one optimiser throughout), evaluated every
    ``evaluate_every * E`` epochs so its curve lines up with the federated ones."""
    data = GraspData.concat([r.train_data for r in robots])
    cfg = robots[0].cfg
    state, opt_state, history = start_state, None, []
    steps = range(rounds)
    for t in progress(steps) if progress else steps:
        rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM_ORACLE, t]))
        result = local_train(model, state, data, cfg, rng, optimizer_state=opt_state, round_idx=t)
        state, opt_state = result.state, result.optimizer_state
        acc = accuracy(model, state, test) if t == rounds - 1 or (t + 1) % evaluate_every == 0 else None
        history.append(RoundRecord(t, acc, result.mean_loss, 0, 0))
    return FederationResult(state, history)


def train_ensemble(model: GraspModel, robots: Sequence[Robot], start_state: State, rounds: int, test: GraspData, evaluate_every: int = 1, progress=None) -> tuple[list[State], list[RoundRecord]]:
    """Each robot trains alone for ``rounds * E`` epochs (its optimiser kept); the ensemble
    averages the robots' raw outputs. Returns the robots' final states and the history."""
    states = [start_state] * len(robots)
    opt_states: list = [None] * len(robots)
    history = []
    steps = range(rounds)
    for t in progress(steps) if progress else steps:
        losses = []
        for k, robot in enumerate(robots):
            result = local_train(model, states[k], robot.train_data, robot.cfg, robot.rng(t), optimizer_state=opt_states[k], round_idx=t)
            states[k], opt_states[k] = result.state, result.optimizer_state
            losses.append(result.mean_loss)
        acc = ensemble_accuracy(model, states, test) if t == rounds - 1 or (t + 1) % evaluate_every == 0 else None
        history.append(RoundRecord(t, acc, float(np.mean(losses)), 0, 0))
    return states, history
