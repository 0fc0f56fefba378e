"""Robot side: local training on the robot's own shard, and scoring received models on its own
validation set. A robot only ever sees global or anonymised models and its own data."""

from __future__ import annotations

import numpy as np

from ..models import GraspModel
from .data import GraspData
from .evaluation import accuracy
from .messages import EvaluationReport, EvaluationRequest, LocalUpdate, State
from .training import TrainConfig, fednova_normalizer, local_train

_STREAM_ROBOT = 101


class Robot:
    def __init__(
        self,
        robot_id: int,
        train: GraspData,
        validation: GraspData,
        cfg: TrainConfig,
        seed: int,
        dominant: str = "",
        replica: int = 0,
    ):
        self.id = robot_id
        self.dominant = (
            dominant  # the robot's dominant category (for reports; training never reads it)
        )
        self.train_data = train
        self.validation = validation
        self.cfg = cfg
        self.seed = seed
        self.replica = replica  # which draw of the training stream (0: the seed's own)

    @property
    def n_train(self) -> int:
        """Training images (what the server learns from every local update's count)."""
        return len(self.train_data)

    @property
    def n_validation(self) -> int:
        """Validation images (each cross-evaluation accuracy is a share of these)."""
        return len(self.validation)

    def rng(self, round_idx: int) -> np.random.Generator:
        """The robot's training stream in round ``round_idx``: batch orders, augmentation draws
        and (through the seed it gives torch) dropout masks. Replica 0 is the seed's own
        stream; replica k > 0 is another, independent draw, for the same seed, robot and round."""
        entropy = [self.seed, _STREAM_ROBOT, self.id, round_idx]
        if self.replica:
            entropy.append(self.replica)
        return np.random.default_rng(np.random.SeedSequence(entropy))

    def train(
        self, model: GraspModel, global_state: State, round_idx: int, prox_mu: float = 0.0
    ) -> LocalUpdate:
        """Train the received global model for E local epochs (fresh optimiser each round)."""
        result = local_train(
            model,
            global_state,
            self.train_data,
            self.cfg,
            self.rng(round_idx),
            prox_mu=prox_mu,
            round_idx=round_idx,
        )
        return LocalUpdate(
            self.id,
            result.state,
            len(self.train_data),
            result.n_steps,
            fednova_normalizer(result.n_steps, self.cfg),
            result.mean_loss,
        )

    def evaluate(self, model: GraspModel, request: EvaluationRequest) -> EvaluationReport:
        """Validation accuracy (percent) of every received model on the request's views of the
        validation images, reported under its token."""
        data = self.validation.views(request.views)
        return EvaluationReport(
            self.id,
            {token: accuracy(model, state, data) for token, state in request.models.items()},
        )
