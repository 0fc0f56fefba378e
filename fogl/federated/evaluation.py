"""Prediction and accuracy: the same ``outputs -> decode -> rectangles -> metric`` path for every
model family, for single models and for output-averaging ensembles."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from ..grasp import correct_flags, grasps_to_rectangles
from ..models import GraspModel
from .data import GraspData
from .messages import State

# Images per forward pass at evaluation time (inference only; a memory, not an accuracy, knob).
EVAL_BATCH = 256


def raw_outputs(model: GraspModel, state: State | None, inputs: torch.Tensor) -> torch.Tensor:
    """Raw outputs of ``model`` with ``state`` loaded (eval mode, no autograd)."""
    if state is not None:
        model.load_state_dict(state)
    model.eval()
    with torch.inference_mode():
        return torch.cat(
            [model(inputs[i : i + EVAL_BATCH]) for i in range(0, len(inputs), EVAL_BATCH)]
        )


def many_outputs(
    model: GraspModel, states: Sequence[State], inputs: torch.Tensor
) -> list[torch.Tensor]:
    """Raw outputs of several models on the same inputs.

    GR-ConvNets run as one stacked network (:meth:`GRConvNet.stacked`, eval mode): one pass for
    all models instead of one state load and pass each. Equal to :func:`raw_outputs` per state up
    to float rounding (tests/federated/test_evaluation.py)."""
    from ..models.grconvnet import GRConvNet

    if not (isinstance(model, GRConvNet) and model.groups == 1 and len(states) > 1):
        return [raw_outputs(model, s, inputs) for s in states]
    from torch.func import functional_call

    n = len(states)
    stacks = model.__dict__.setdefault("_eval_stacks", {})  # n -> stacked network, built once
    if n not in stacks:
        stacks[n] = model.stacked(n).to(inputs.device).eval()
    stack = stacks[n]
    packed = {k: torch.cat([s[k] for s in states]) for k, v in states[0].items() if v.dim() > 0}
    outs = []
    with torch.inference_mode():
        for i in range(0, len(inputs), EVAL_BATCH):
            x = inputs[i : i + EVAL_BATCH]
            y = functional_call(stack, packed, (x.repeat(1, n, 1, 1),))
            outs.append(y.view(len(x), n, -1, *y.shape[2:]))
    y = torch.cat(outs)
    return [y[:, k] for k in range(n)]


def ensemble_outputs(
    model: GraspModel,
    states: Sequence[State],
    inputs: torch.Tensor,
    weights: Sequence[float] | None = None,
) -> torch.Tensor:
    """Weighted mean of raw outputs over models (uniform by default)."""
    w = (
        np.full(len(states), 1.0 / len(states))
        if weights is None
        else np.asarray(weights, float) / np.sum(weights)
    )
    return sum(out * float(wi) for out, wi in zip(many_outputs(model, states, inputs), w))


def correct_from_outputs(model: GraspModel, outputs: torch.Tensor, data: GraspData) -> np.ndarray:
    """Per-image correctness of the decoded top-1 grasps (decoded on the CPU)."""
    return correct_flags(grasps_to_rectangles(model.decode(outputs.cpu())), data.rectangles)


def accuracy(model: GraspModel, state: State | None, data: GraspData) -> float:
    """Grasp accuracy (percent) of one model on ``data``."""
    return 100.0 * float(
        correct_from_outputs(model, raw_outputs(model, state, data.inputs), data).mean()
    )


def ensemble_accuracy(
    model: GraspModel, states: Sequence[State], data: GraspData, weights=None
) -> float:
    """Grasp accuracy (percent) of the output-averaging ensemble of ``states``."""
    return 100.0 * float(
        correct_from_outputs(
            model, ensemble_outputs(model, states, data.inputs, weights), data
        ).mean()
    )
