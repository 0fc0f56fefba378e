"""How the server reaches its robots: ask some of them to train, or to score models.

The simulator's robots live in this process (:class:`LocalFleet`); a deployment reaches them over
the network. Either way a fleet returns the replies that arrived: a robot that failed or timed out
is absent from the list, and the round goes on without it
(:func:`fogl.federated.loop.federated_round`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..models import GraspModel
from .cohort import train_robots
from .data import GraspData
from .evaluation import correct_from_outputs, many_outputs
from .messages import EvaluationReport, EvaluationRequest, LocalUpdate, State
from .robot import Robot


class Fleet(Protocol):
    def train(
        self,
        model: GraspModel,
        robots: Sequence[Robot],
        starts: Sequence[State],
        round_idx: int,
        prox_mu: float,
    ) -> list[LocalUpdate]:
        """The local updates of ``robots`` (robot k from ``starts[k]``) that arrived, in robot
        order."""
        ...

    def evaluate(
        self, model: GraspModel, robots: Sequence[Robot], request: EvaluationRequest
    ) -> list[EvaluationReport]:
        """The reports on ``request``'s models that arrived, in robot order."""
        ...


@dataclass
class LocalFleet:
    """Robots in this process. ``cohort``: train them in one stacked network
    (:mod:`fogl.federated.cohort`); ``batched``: score models on all robots' validation images in
    one pass per model (:func:`evaluate_on_robots`). Both give the robot-by-robot results."""

    cohort: bool = True
    batched: bool = True

    def train(self, model, robots, starts, round_idx, prox_mu):
        return train_robots(model, robots, starts, round_idx, prox_mu, self.cohort)

    def evaluate(self, model, robots, request):
        return evaluate_on_robots(model, robots, request, self.batched)


def evaluate_on_robots(
    model: GraspModel, robots: Sequence[Robot], request: EvaluationRequest, batched: bool = True
) -> list[EvaluationReport]:
    """Every robot's report on the request's models.

    Each robot scores a model on ``request.views`` exact views of each of its validation images
    (:mod:`fogl.data.views`). ``batched=False`` asks each robot in turn (the protocol as a
    deployment runs it). ``batched`` is the simulator's shortcut with the same result: one
    forward pass per model over all robots' viewed validation images, then each robot's accuracy
    from its own images only.
    """
    if not batched:
        return [robot.evaluate(model, request) for robot in robots]
    k = request.views
    pooled = GraspData.concat([r.validation.views(k) for r in robots])
    bounds = np.cumsum([0] + [k * len(r.validation) for r in robots])
    reports = [EvaluationReport(r.id) for r in robots]
    tokens = list(request.models)
    for token, outputs in zip(
        tokens, many_outputs(model, [request.models[t] for t in tokens], pooled.inputs)
    ):
        ok = correct_from_outputs(model, outputs, pooled)
        for n, report in enumerate(reports):
            report.accuracy[token] = 100.0 * float(ok[bounds[n] : bounds[n + 1]].mean())
    return reports
