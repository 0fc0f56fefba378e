"""Plain messages between robots and the server (state dicts, counts, metric dicts), so another
transport (e.g. Flower across machines) can carry them unchanged."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

State = dict[str, torch.Tensor]


@dataclass
class LocalUpdate:
    """Robot -> server after local training."""

    robot: int
    state: State
    n_samples: int  # training images (FedAvg weight)
    n_steps: int  # optimiser steps taken (tau_i)
    normalizer: (
        float  # FedNova's a_i = ||a_i||_1 for the robot's optimiser (tau_i without momentum)
    )
    mean_loss: float


@dataclass
class EvaluationRequest:
    """Server -> robot for FOGL's cross-evaluation: models under opaque tokens, each to be scored
    on this many exact views of every validation image."""

    models: dict[str, State]
    views: int = 1


@dataclass
class EvaluationReport:
    """Robot -> server: validation accuracy (percent) of each received model, by token."""

    robot: int
    accuracy: dict[str, float] = field(default_factory=dict)


def state_bytes(state: State) -> int:
    """Bytes needed to send a state dict (tensor payloads)."""
    return sum(t.numel() * t.element_size() for t in state.values())
