"""Server side: aggregation (through the strategy objects) and knowledge distillation on the
server's auxiliary set (FedDF, FedDistill)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..models import GraspModel
from .data import GraspData
from .evaluation import raw_outputs
from .messages import State
from .training import make_optimizer

_STREAM_SERVER = 202


@dataclass(frozen=True)
class DistillConfig:
    steps: int  # optimiser steps per round
    batch_size: int
    lr: float  # Adam learning rate (FedDF uses Adam)
    gt_weight: float  # FedDistill: weight of the ground-truth loss beside the distillation loss
    batchnorm: str = "frozen"  # frozen: BatchNorm normalises with, and keeps, the robots'
    # running statistics while distilling; train: batch statistics, running ones updated


BATCHNORM_MODES = ("frozen", "train")


def freeze_batchnorm(model: torch.nn.Module) -> None:
    """Put every BatchNorm layer of ``model`` in eval mode: it normalises with its running
    statistics and leaves them unchanged (the rest of the model keeps its mode)."""
    for m in model.modules():
        if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
            m.eval()


class Server:
    """Holds the workspace model and, when the scenario has one, the auxiliary set."""

    def __init__(
        self, model: GraspModel, aux: GraspData | None, distill: DistillConfig | None, seed: int
    ):
        self.model = model
        self.aux = aux
        self.distill_cfg = distill
        self.seed = seed

    @property
    def parameter_names(self) -> set[str]:
        return {name for name, _ in self.model.named_parameters()}

    def rng(self, round_idx: int, *stream: int) -> np.random.Generator:
        return np.random.default_rng(
            np.random.SeedSequence([self.seed, _STREAM_SERVER, round_idx, *stream])
        )

    def distill(
        self, student: State, teachers: Sequence[State], round_idx: int, labelled: bool
    ) -> State:
        """Fine-tune ``student`` on auxiliary batches toward the teachers' mean raw outputs.

        FedDF (Lin et al. 2020) uses unlabelled auxiliary images (``labelled=False``): loss = the
        model's distillation loss to the teacher ensemble. FedDistill (``labelled=True``) adds the
        ground-truth loss weighted by ``gt_weight``. Teacher outputs are computed once per round
        for the images the steps will draw (each teacher's state loaded once). With
        ``batchnorm = "frozen"`` the student's BatchNorm layers stay in eval mode, so the
        server's domain never enters the running statistics the robots' data set.
        """
        cfg = self.distill_cfg
        if self.aux is None or cfg is None:
            raise ValueError(
                "distillation needs an auxiliary set on the server (scenario 'cornell' or "
                "'jacquard')"
            )
        if cfg.steps == 0 or not teachers:
            return student
        rng = self.rng(round_idx)
        n = len(self.aux)
        picks = [
            rng.choice(n, size=min(cfg.batch_size, n), replace=False) for _ in range(cfg.steps)
        ]
        used = np.unique(np.concatenate(picks))
        position = {int(i): k for k, i in enumerate(used)}
        inputs = self.aux.inputs[torch.from_numpy(used)]
        teacher = sum(raw_outputs(self.model, t, inputs) for t in teachers) / len(teachers)
        self.model.load_state_dict(student)
        self.model.train()
        if cfg.batchnorm == "frozen":  # the server's images must not move the robots' statistics
            freeze_batchnorm(self.model)
        torch.manual_seed(int(rng.integers(2**62)))
        opt = make_optimizer(self.model.parameters(), "adam", cfg.lr)
        for idx in picks:
            rows = torch.tensor([position[int(i)] for i in idx])
            out = self.model(inputs[rows])
            loss = self.model.distillation_loss(out, teacher[rows])
            if labelled:
                loss = loss + cfg.gt_weight * self.model.loss(
                    out, self.model.targets(self.aux.rectangles[idx], rng).to(out.device)
                )
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        return {k: v.detach().clone() for k, v in self.model.state_dict().items()}
