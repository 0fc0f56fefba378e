"""Local training: the one loop every robot (and central training) runs.

Mini-batches are drawn from a seeded permutation each epoch, all of the same size (see
:func:`batches`). Augmentation and regression-target choices
draw from the same seeded generator, and torch's generator (dropout) is seeded from it too, so a
(seed, robot, round) triple fixes the run.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np
import torch

from ..data.augment import AugmentConfig, augment_batch
from ..models import GraspModel
from .data import GraspData
from .messages import State

OPTIMIZERS = ("sgd", "adam")
# Arithmetic of the local-training forward pass (robots, Oracle, lone robots, pretraining).
# "bfloat16": autocast (CPU or CUDA) - convolutions and matrix products in bfloat16; weights,
# gradients, loss and optimiser stay float32. It pays on GPUs and on CPUs with AMX / AVX512-BF16
# (reports/precision.md); evaluation and the server's distillation always run in float32.
PRECISIONS = ("float32", "bfloat16")


@dataclass(frozen=True)
class TrainConfig:
    epochs: int  # local epochs E per round
    batch_size: int
    optimizer: str  # sgd | adam
    lr: float
    momentum: float  # SGD momentum (the paper: 0.9)
    weight_decay: float
    augment: AugmentConfig
    lr_decay: float  # learning rate multiplied by this every communication round
    precision: str  # float32 | bfloat16 (see PRECISIONS)

    def lr_at(self, round_idx: int) -> float:
        return self.lr * self.lr_decay**round_idx


@dataclass
class TrainResult:
    state: State
    optimizer_state: dict
    n_steps: int
    mean_loss: float


def forward_precision(cfg: TrainConfig, device_type: str = "cpu"):
    """The context a training forward pass on ``device_type`` runs in (``cfg.precision``); take
    the loss of its output ``.float()``."""
    if cfg.precision == "bfloat16":
        return torch.autocast(device_type, dtype=torch.bfloat16)
    if cfg.precision == "float32":
        return contextlib.nullcontext()
    raise ValueError(f"unknown precision {cfg.precision!r}; known: {PRECISIONS}")


def make_optimizer(
    params, kind: str, lr: float, momentum: float = 0.0, weight_decay: float = 0.0
) -> torch.optim.Optimizer:
    # foreach: one fused update over all tensors (the per-tensor loop costs ~10% of a CPU step)
    if kind == "sgd":
        return torch.optim.SGD(
            params, lr=lr, momentum=momentum, weight_decay=weight_decay, foreach=True
        )
    if kind == "adam":
        return torch.optim.Adam(params, lr=lr, weight_decay=weight_decay, foreach=True)
    raise ValueError(f"unknown optimizer {kind!r}; known: {OPTIMIZERS}")


def batches(n: int, batch_size: int, rng: np.random.Generator) -> list[np.ndarray]:
    """One epoch of mini-batch indices over ``n`` items: ``ceil(n / B)`` batches of exactly ``B``
    (the last one completed with the first items of the epoch's permutation), or one batch of all
    ``n`` when ``n <= B``. Equal batch sizes let every robot's step run in one stacked
    computation."""
    order = rng.permutation(n)
    if n <= batch_size:
        return [order]
    k = -(-n // batch_size)
    return list(np.concatenate([order, order[: k * batch_size - n]]).reshape(k, batch_size))


def fednova_normalizer(n_steps: int, cfg: TrainConfig) -> float:
    """FedNova's ||a_i||_1 (Wang et al. 2020): tau for plain SGD (and, by our choice, for Adam);
    with momentum rho, a_i = sum_{k=1..tau} (1 - rho^k) / (1 - rho) (the reference code's
    accumulated ``local_counter``)."""
    rho = cfg.momentum if cfg.optimizer == "sgd" else 0.0
    if rho == 0.0:
        return float(n_steps)
    k = np.arange(1, n_steps + 1)
    return float(np.sum((1.0 - rho**k) / (1.0 - rho)))


def local_train(
    model: GraspModel,
    state: State,
    data: GraspData,
    cfg: TrainConfig,
    rng: np.random.Generator,
    epochs: int | None = None,
    prox_mu: float = 0.0,
    optimizer_state: dict | None = None,
    round_idx: int = 0,
) -> TrainResult:
    """Train ``model`` from ``state`` on ``data`` for ``epochs`` (default ``cfg.epochs``).

    Args:
        prox_mu: FedProx's proximal coefficient: adds ``mu / 2 * ||w - w_start||^2`` to the loss.
        optimizer_state: resume an optimiser (central training and lone robots keep theirs);
            federated robots start a fresh optimiser every round.
        round_idx: the communication round, which sets the learning rate (``cfg.lr_at``).

    Returns:
        the trained state (cloned), the optimiser state, step count and mean batch loss.
    """
    model.load_state_dict(state)
    model.train()
    torch.manual_seed(int(rng.integers(2**62)))
    params = list(model.parameters())
    opt = make_optimizer(
        params, cfg.optimizer, cfg.lr_at(round_idx), cfg.momentum, cfg.weight_decay
    )
    if optimizer_state is not None:
        opt.load_state_dict(optimizer_state)
        for group in opt.param_groups:
            group["lr"] = cfg.lr_at(round_idx)
    anchor = [p.detach().clone() for p in params] if prox_mu > 0 else None
    steps, loss_sum = 0, 0.0
    for _ in range(cfg.epochs if epochs is None else epochs):
        for idx in batches(len(data), cfg.batch_size, rng):
            x, rects = augment_batch(
                data.inputs[torch.from_numpy(idx)], data.rectangles[idx], cfg.augment, rng
            )
            with forward_precision(cfg, x.device.type):
                outputs = model(x)
            loss = model.loss(outputs.float(), model.targets(rects, rng).to(x.device))
            loss_sum += float(loss.detach())
            if anchor is not None:
                loss = loss + 0.5 * prox_mu * sum(
                    ((p - a) ** 2).sum() for p, a in zip(params, anchor)
                )
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            steps += 1
    trained = {k: v.detach().clone() for k, v in model.state_dict().items()}
    return TrainResult(trained, opt.state_dict(), steps, loss_sum / max(steps, 1))
