"""The interface every grasp model family implements, so that training, evaluation, ensembling
and distillation run the same ``predict -> grasps -> accuracy`` path for all of them."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn


class GraspModel(nn.Module):
    """A network plus its output encoding.

    * ``forward(x)``: ``(B, 4, S, S)`` input -> raw outputs (maps ``(B, 4, S, S)`` for GR-ConvNet,
      vectors ``(B, 6)`` for the regressors). Raw outputs are what ensembles average and what
      distillation matches.
    * ``targets(rectangles, rng)``: training targets from ``(B, G, 4, 2)`` NaN-padded positive
      rectangles in working pixels.
    * ``loss(outputs, targets)``: scalar training loss (mean over the batch).
    * ``distillation_loss(outputs, teacher_outputs)``: scalar loss pulling outputs toward a
    teacher's.
    * ``decode(outputs)``: ``(B, 5)`` top-1 grasps ``(cx, cy, theta, opening, jaw)``, pixels /
    radians.
    """

    image_size: int

    def targets(self, rectangles: np.ndarray, rng: np.random.Generator) -> torch.Tensor:
        raise NotImplementedError

    def loss(self, outputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def distillation_loss(
        self, outputs: torch.Tensor, teacher_outputs: torch.Tensor
    ) -> torch.Tensor:
        return self.loss(outputs, teacher_outputs)

    def decode(self, outputs: torch.Tensor) -> np.ndarray:
        raise NotImplementedError
