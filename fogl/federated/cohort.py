"""Cohort training: all robots of a round train in one stacked GR-ConvNet (simulator fast path).

Each robot's local training is exactly :func:`fogl.federated.training.local_train` — the same
seeded batches, augmentation draws and optimiser maths (Adam with per-robot step counts, SGD with
momentum, FedProx's proximal term) — but the robots' forward and backward passes run as one
grouped-convolution network (:meth:`GRConvNet.stacked`), so a round costs a few large tensor
operations instead of many tiny ones. Robots are ordered by batches per epoch; at every step the
still-active robots form a prefix of the stack, so finished robots simply drop off the end.

The results equal the per-robot loop up to floating-point rounding (tests/federated/test_cohort.py).
Where the whole stack does not fit in the device's memory, :func:`train_in_chunks` trains it a few
robots at a time, with the same updates up to the same rounding.

Dropout draws each robot's masks from its own generator, seeded as the loop seeds torch's, so on
the CPU the masks are the loop's. It applies to GR-ConvNet and robots holding at least one batch
of images;
:func:`can_train_together` says when, and :func:`train_robots` falls back to the loop otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch.func import functional_call

from ..data.augment import random_affines, warp_images
from ..grasp import transform_rectangles
from ..models.grconvnet import GRConvNet
from .messages import LocalUpdate, State
from .robot import Robot
from .training import TrainConfig, batches, fednova_normalizer, forward_precision

ADAM_BETAS = (0.9, 0.999)  # torch.optim.Adam's defaults, as the per-robot loop uses
ADAM_EPS = 1e-8


def can_train_together(model, robots: Sequence[Robot], cfg: TrainConfig) -> bool:
    return (
        isinstance(model, GRConvNet)
        and model.groups == 1
        and len(robots) > 1
        and all(len(r.train_data) >= cfg.batch_size for r in robots)
    )


def train_robots(
    model,
    robots: Sequence[Robot],
    start: State | Sequence[State],
    round_idx: int,
    prox_mu: float,
    cohort: bool = True,
) -> list[LocalUpdate]:
    """Every robot's local update for one round (stacked when possible, else one by one).

    ``start`` is the global model, or one start model per robot (FOGL's Step-2 clusters each
    send their own)."""
    starts = [start] * len(robots) if isinstance(start, dict) else list(start)
    cfg = robots[0].cfg
    if cohort and can_train_together(model, robots, cfg):
        return train_in_chunks(model, robots, starts, round_idx, prox_mu)
    return [robot.train(model, s, round_idx, prox_mu) for robot, s in zip(robots, starts)]


def train_in_chunks(
    model: GRConvNet,
    robots: Sequence[Robot],
    starts: Sequence[State],
    round_idx: int,
    prox_mu: float,
    chunk: int | None = None,
) -> list[LocalUpdate]:
    """The cohort in stacks of at most ``chunk`` robots, in robot order.

    A robot's update depends only on its own start, data and seeded draws, never on which robots
    share its stack, so chunking leaves every update unchanged, up to the rounding of convolution
    kernels picked for another number of groups (as when the stack shrinks). Without ``chunk``
    the stack starts whole; when the device runs out of memory it halves and the round restarts
    (each robot's generator is recreated from its seed, so nothing is consumed twice), and the
    size that fit is kept for the model's later rounds: the cohort sizes itself to the free
    memory."""
    size = chunk or getattr(model, "_cohort_chunk", len(robots))
    while True:
        try:
            updates: list[LocalUpdate] = []
            for i in range(0, len(robots), size):
                part = slice(i, i + size)
                updates += train_cohort(model, robots[part], starts[part], round_idx, prox_mu)
            return updates
        except torch.cuda.OutOfMemoryError:
            if chunk or size == 1:
                raise
            size = math.ceil(size / 2)
            model._cohort_chunk = size
            _stack_cache(model).clear()  # the stacks that did not fit
            torch.cuda.empty_cache()


def _stack_cache(model: GRConvNet) -> dict[int, GRConvNet]:
    if not hasattr(model, "_stacks"):
        model._stacks = {}
    return model._stacks


def _stack(model: GRConvNet, n: int) -> GRConvNet:
    cache = _stack_cache(model)
    if n not in cache:
        cache[n] = model.stacked(n).to(next(model.parameters()).device).train()
    return cache[n]


def train_cohort(
    model: GRConvNet,
    robots: Sequence[Robot],
    start: State | Sequence[State],
    round_idx: int,
    prox_mu: float,
) -> list[LocalUpdate]:
    cfg: TrainConfig = robots[0].cfg
    b = cfg.batch_size
    rngs = [r.rng(round_idx) for r in robots]
    device = next(model.parameters()).device
    # local_train seeds torch's generator (its dropout masks) with each robot's first draw
    generators = [torch.Generator(device).manual_seed(int(rng.integers(2**62))) for rng in rngs]
    per_epoch = [math.ceil(len(r.train_data) / b) for r in robots]
    order = sorted(range(len(robots)), key=lambda k: (-per_epoch[k], k))  # active robots = a prefix
    n = len(robots)
    starts = [start] * n if isinstance(start, dict) else list(start)
    ordered = [starts[k] for k in order]
    names = {name for name, _ in model.named_parameters()}
    params = {
        k: _stacked([s[k] for s in ordered]).requires_grad_(True)
        for k, v in starts[0].items()
        if k in names
    }
    buffers = {
        k: _stacked([s[k] for s in ordered])
        for k, v in starts[0].items()
        if v.dim() > 0 and k not in names
    }
    rows = {k: v.shape[0] // n for k, v in {**params, **buffers}.items()}
    anchor = {k: v.detach().clone() for k, v in params.items()} if prox_mu > 0 else None
    exp_avg = {k: torch.zeros_like(v) for k, v in params.items()}
    exp_avg_sq = (
        {k: torch.zeros_like(v) for k, v in params.items()} if cfg.optimizer == "adam" else None
    )
    steps = np.zeros(n)  # per position in `order`
    loss_sums = np.zeros(n)
    lr = cfg.lr_at(round_idx)
    size = model.image_size
    for _ in range(cfg.epochs):
        plans = {k: batches(len(robots[k].train_data), b, rngs[k]) for k in range(n)}
        for s in range(max(per_epoch)):
            m = sum(1 for k in order if per_epoch[k] > s)
            active = order[:m]
            inputs, rects, matrices = [], [], []
            for k in active:
                data, idx = robots[k].train_data, plans[k][s]
                inputs.append(data.inputs[torch.from_numpy(idx)])
                rects.append(data.rectangles[idx])
                if cfg.augment.enabled:
                    matrices.append(random_affines(b, size, cfg.augment, rngs[k]))
            x = torch.cat(inputs)
            g = max(r.shape[1] for r in rects)
            r_all = np.concatenate(
                [
                    np.pad(r, ((0, 0), (0, g - r.shape[1]), (0, 0), (0, 0)), constant_values=np.nan)
                    for r in rects
                ]
            )
            if matrices:
                mats = np.concatenate(matrices)
                x = warp_images(x, mats)
                r_all = np.stack(
                    [transform_rectangles(r, mm) for r, mm in zip(r_all, mats)]
                ).astype(np.float32)
            y = model.targets(r_all).to(x.device)
            # (m * B, 4, S, S) robot-major -> (B, 4m, S, S) with robot j on channels [4j, 4j + 4)
            x = x.view(m, b, 4, size, size).transpose(0, 1).reshape(b, 4 * m, size, size)
            y = y.view(m, b, 4, size, size).transpose(0, 1).reshape(b, 4 * m, size, size)
            sub = {k: v[: rows[k] * m] for k, v in params.items()}
            sub.update({k: v[: rows[k] * m] for k, v in buffers.items()})
            with forward_precision(cfg, x.device.type):
                drop = _robot_dropout(model.dropout_p, [generators[k] for k in active])
                out = functional_call(_stack(model, m), sub, (x, drop)).float()
            per_robot = (
                F.smooth_l1_loss(out, y, reduction="none")
                .view(b, m, 4, size, size)
                .mean(dim=(0, 3, 4))
                .sum(dim=1)
            )
            loss = per_robot.sum()
            if anchor is not None:
                loss = loss + 0.5 * prox_mu * sum(
                    ((sub[k] - anchor[k][: rows[k] * m]) ** 2).sum() for k in params
                )
            grads = torch.autograd.grad(loss, [params[k] for k in params])
            steps[:m] += 1
            loss_sums[:m] += per_robot.detach().double().numpy()
            with torch.no_grad():
                _optimizer_step(cfg, params, grads, exp_avg, exp_avg_sq, steps, rows, m, lr)
    updates: list[LocalUpdate] = [None] * n  # type: ignore[list-item]
    for pos, k in enumerate(order):
        state = {}
        for key, ref in starts[k].items():
            if key in params:
                state[key] = params[key].detach()[pos * rows[key] : (pos + 1) * rows[key]].clone()
            elif key in buffers:
                state[key] = buffers[key][pos * rows[key] : (pos + 1) * rows[key]].clone()
            else:  # BatchNorm's num_batches_tracked: one increment per training step
                state[key] = ref + int(steps[pos])
        updates[k] = LocalUpdate(
            robots[k].id,
            state,
            len(robots[k].train_data),
            int(steps[pos]),
            fednova_normalizer(int(steps[pos]), cfg),
            float(loss_sums[pos] / steps[pos]),
        )
    return updates


def _robot_dropout(p: float, generators: Sequence[torch.Generator]):
    """Dropout on stacked features, robot ``j``'s mask drawn from ``generators[j]`` exactly as
    ``F.dropout`` draws it on the robot's own (channels-last) features; None without dropout."""
    if p == 0:
        return None

    def apply(x: torch.Tensor) -> torch.Tensor:  # (B, C m, H, W), robot j on [jC, (j + 1)C)
        b, cm, h, w = x.shape
        shape = (b, cm // len(generators), h, w)
        masks = [
            torch.empty(
                shape, dtype=x.dtype, device=x.device, memory_format=torch.channels_last
            ).bernoulli_(1 - p, generator=g)
            for g in generators
        ]
        return x * torch.cat(masks, dim=1) * (1 / (1 - p))

    return apply


def _stacked(tensors: Sequence[torch.Tensor]) -> torch.Tensor:
    """The robots' tensors concatenated along dim 0 (channels-last for conv weights, as the model
    keeps them)."""
    out = torch.cat([t.detach() for t in tensors]).clone()
    return out.contiguous(memory_format=torch.channels_last) if out.dim() == 4 else out


def _robot_rows(t: torch.Tensor, m: int, copy_ok: bool = False) -> torch.Tensor:
    """``t`` as ``(m, -1)``, one row per robot; a view (so updates land in ``t``) unless
    ``copy_ok``.
    Channels-last conv weights are contiguous once their channel axis is moved last."""
    if t.dim() == 4:
        t = t.permute(0, 2, 3, 1)
    return t.reshape(m, -1) if copy_ok else t.view(m, -1)


def _optimizer_step(
    cfg: TrainConfig, params, grads, exp_avg, exp_avg_sq, steps, rows, m, lr
) -> None:
    """One step for the first ``m`` robots of the stack, with torch's Adam / SGD arithmetic.

    Each tensor is viewed as ``(m, -1)`` (robot-major), so per-robot quantities (Adam's bias
    corrections from each robot's own step count) broadcast as an ``(m, 1)`` column."""
    device = next(iter(params.values())).device
    if cfg.optimizer == "adam":
        b1, b2 = ADAM_BETAS
        t = torch.as_tensor(steps[:m], dtype=torch.float32, device=device).view(m, 1)
        step_size = lr / (1 - b1**t)
        bias2_sqrt = torch.sqrt(1 - b2**t)
    else:
        first = torch.as_tensor(steps[:m] == 1, device=device).view(m, 1)
    for (key, p), grad in zip(params.items(), grads):
        n_rows = rows[key] * m
        w = _robot_rows(p.data[:n_rows], m)
        gr = _robot_rows(grad[:n_rows], m, copy_ok=True)
        if cfg.weight_decay:
            gr = gr.add(w, alpha=cfg.weight_decay)
        if cfg.optimizer == "adam":
            mom, sq = (
                _robot_rows(exp_avg[key][:n_rows], m),
                _robot_rows(exp_avg_sq[key][:n_rows], m),
            )
            mom.lerp_(gr, 1 - b1)
            sq.mul_(b2).addcmul_(gr, gr, value=1 - b2)
            denom = (sq.sqrt() / bias2_sqrt).add_(ADAM_EPS)
            w.addcdiv_(mom * step_size, denom, value=-1.0)
        elif cfg.momentum:  # SGD with momentum (torch: the first step's buffer is the gradient)
            buf = _robot_rows(exp_avg[key][:n_rows], m)
            buf.copy_(torch.where(first, gr, buf * cfg.momentum + gr))
            w.add_(buf, alpha=-lr)
        else:
            w.add_(gr, alpha=-lr)
