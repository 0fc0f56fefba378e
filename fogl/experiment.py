"""Building a simulation from prepared data and a partition: the robots, the server, the test
set and the workspace model. Stages and tools call this; it holds no policy of its own."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .data.augment import AugmentConfig, augment_batch
from .data.prepared import PreparedDataset
from .federated.data import GraspData
from .federated.robot import Robot
from .federated.server import DistillConfig, Server
from .federated.training import TrainConfig
from .models import GraspModel, ModelConfig, build_model

SCENARIOS = ("none", "cornell", "jacquard")
_STREAM_INIT, _STREAM_AUX = 401, 402


@dataclass
class Environment:
    model: GraspModel
    robots: list[Robot]
    server: Server
    test: GraspData
    seed: int


def initial_state(model_cfg: ModelConfig, seed: int) -> dict:
    """A seeded random initialisation (the same seed gives the same weights)."""
    torch.manual_seed(int(np.random.SeedSequence([seed, _STREAM_INIT]).generate_state(1)[0]))
    return {k: v.detach().clone() for k, v in build_model(model_cfg).state_dict().items()}


def augmented_copies(data: GraspData, copies: int, augment: AugmentConfig, seed: int) -> GraspData:
    """``copies`` versions of ``data``: the original and ``copies - 1`` seeded augmentations
    (the paper enriches the 168-image Cornell auxiliary set x6 to 1008 images)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM_AUX]))
    parts = [data]
    for _ in range(copies - 1):
        x, rects = augment_batch(data.inputs, data.rectangles, augment, rng)
        parts.append(GraspData(x, rects, data.rows))
    return GraspData.concat(parts)


def build_environment(
    cornell: PreparedDataset,
    partition: dict,
    model_cfg: ModelConfig,
    train_cfg: TrainConfig,
    seed: int,
    scenario: str = "none",
    jacquard: PreparedDataset | None = None,
    distill_cfg: DistillConfig | None = None,
    aux_copies: int = 1,
) -> Environment:
    """Robots from ``partition`` (see :func:`fogl.data.partition.make_partition`), a server holding
    the scenario's auxiliary set (``none``: no data; ``cornell``: the ``others`` images, augmented
    ``aux_copies`` times; ``jacquard``: the Jacquard-layout set), and the test set."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; known: {SCENARIOS}")
    everything = GraspData.from_prepared(cornell)
    robots = [
        Robot(r["robot"], everything.subset(r["train"]), everything.subset(r["validation"]), train_cfg, seed, r["dominant_category"])
        for r in partition["robots"]
    ]
    aux = None
    if scenario == "cornell":
        aux = augmented_copies(everything.subset(partition["auxiliary"]), aux_copies, train_cfg.augment, seed)
    elif scenario == "jacquard":
        if jacquard is None:
            raise ValueError("scenario 'jacquard' needs the prepared Jacquard set")
        aux = GraspData.from_prepared(jacquard)
    model = build_model(model_cfg)
    return Environment(model, robots, Server(model, aux, distill_cfg, seed), everything.subset(partition["test"]), seed)
