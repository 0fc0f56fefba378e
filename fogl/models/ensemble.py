"""The FOGL output ensemble as one module (what ``mlflow.pytorch.log_model`` stores)."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn

from .base import GraspModel


class OutputEnsemble(GraspModel):
    """Averages the raw outputs of its members (maps or vectors), optionally weighted, then
    decodes like its members. ``forward``: ``(B, 4, S, S)`` -> the members' output shape."""

    def __init__(self, members: Sequence[GraspModel], weights: Sequence[float] | None = None):
        super().__init__()
        self.members = nn.ModuleList(members)
        w = (
            torch.ones(len(members))
            if weights is None
            else torch.as_tensor(list(weights), dtype=torch.float32)
        )
        self.register_buffer("weights", w / w.sum())
        self.image_size = members[0].image_size

    def forward(self, x):
        return sum(w * m(x) for w, m in zip(self.weights, self.members))

    def targets(self, rectangles, rng=None):
        return self.members[0].targets(rectangles, rng)

    def loss(self, outputs, targets):
        return self.members[0].loss(outputs, targets)

    def decode(self, outputs):
        return self.members[0].decode(outputs)


def ensemble_from_states(build, states, weights=None) -> OutputEnsemble:
    """An :class:`OutputEnsemble` of ``build()`` models loaded with ``states``, in eval mode, its
    weights in the default (contiguous) memory format: torch.export's archive, which
    ``mlflow.pytorch.log_model`` writes, warns on channels-last weights."""
    members = []
    for s in states:
        m = build()
        m.load_state_dict(s)
        members.append(m)
    return OutputEnsemble(members, weights).to(memory_format=torch.contiguous_format).eval()
