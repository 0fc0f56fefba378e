"""The simulated federation of one run: the workspace model, the robots, the server, the test set
and the round schedule, built from prepared data and a partition."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from ..data.augment import AugmentConfig, augment_batch
from ..data.prepared import PreparedDataset
from ..models import GraspModel, ModelConfig, build_model
from .data import GraspData
from .fleet import Fleet, LocalFleet
from .robot import Robot
from .server import DistillConfig, Server
from .training import TrainConfig

SCENARIOS = ("none", "cornell", "jacquard")
_STREAM_INIT, _STREAM_AUX = 401, 402


@dataclass
class Environment:
    """Everything a round loop touches. ``server_eval`` is the server's un-augmented set (what
    FOGL scores models on and Exp 4 pretrains on), None when the server holds no data."""

    model: GraspModel
    robots: list[Robot]
    server: Server
    test: GraspData
    seed: int
    server_eval: GraspData | None = None
    device: torch.device = torch.device("cpu")  # where the model, the data and the states live
    fleet: Fleet = field(default_factory=LocalFleet)  # how the server reaches the robots


@dataclass(frozen=True)
class Schedule:
    """The round budget of a run: ``rounds`` communication rounds, the test accuracy recorded every
    ``evaluate_every`` rounds and at the last one (``0``: never)."""

    rounds: int
    evaluate_every: int = 1

    def evaluates(self, round_idx: int, stopping: bool = False) -> bool:
        """Whether round ``round_idx`` (0-based, counted over the whole budget) records the test
        accuracy; ``stopping``: the run ends after this round although budget is left."""
        if self.evaluate_every <= 0:
            return False
        last = stopping or round_idx == self.rounds - 1
        return last or (round_idx + 1) % self.evaluate_every == 0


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
    heldout: PreparedDataset | None = None,
    device: str = "cpu",
    replica: int = 0,
) -> Environment:
    """Robots from ``partition`` (see :func:`fogl.data.partition.make_partition`), a server holding
    the scenario's auxiliary set (``none``: no data; ``cornell``: the ``others`` images;
    ``jacquard``: the Jacquard-layout set; either augmented ``aux_copies`` times, while
    ``server_eval`` keeps the set's own images once), and the test set: the
    partition's test split, and every ``heldout`` image (new views of the Cornell objects); the
    model and every image on ``device``, once. ``replica``: which draw of the robots' training
    streams (see :meth:`Robot.rng`); every other draw of ``seed`` is the same for all."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; known: {SCENARIOS}")
    if scenario == "jacquard" and jacquard is None:
        raise ValueError("scenario 'jacquard' needs the prepared Jacquard set")
    device = torch.device(device)
    everything = GraspData.from_prepared(cornell).to(device)
    robots = [
        Robot(
            r["robot"],
            everything.subset(r["train"]),
            everything.subset(r["validation"]),
            train_cfg,
            seed,
            r["dominant_category"],
            replica,
        )
        for r in partition["robots"]
    ]
    server_eval = None
    if scenario == "cornell":
        server_eval = everything.subset(partition["auxiliary"])
    elif scenario == "jacquard":
        server_eval = GraspData.from_prepared(jacquard).to(device)
    model, server = build_server(
        model_cfg, train_cfg, seed, server_eval, distill_cfg, aux_copies, device
    )
    test = everything.subset(partition["test"])
    if heldout is not None and len(heldout):
        test = GraspData.concat([test, GraspData.from_prepared(heldout).to(device)])
    return Environment(model, robots, server, test, seed, server_eval, device)


def build_server(
    model_cfg: ModelConfig,
    train_cfg: TrainConfig,
    seed: int,
    server_eval: GraspData | None,
    distill_cfg: DistillConfig | None,
    aux_copies: int,
    device: torch.device,
) -> tuple[GraspModel, Server]:
    """The workspace model on ``device`` and the server, holding ``server_eval`` augmented
    ``aux_copies`` times (no data: None). A deployment's server builds the same."""
    aux = None
    if server_eval is not None:
        aux = augmented_copies(server_eval, aux_copies, train_cfg.augment, seed)
    model = build_model(model_cfg).to(device)
    return model, Server(model, aux, distill_cfg, seed)
