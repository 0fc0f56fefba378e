"""A tiny in-memory world for fast simulator tests (16 px images, 4 robots)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from fogl.data.categories import ROBOT_CATEGORIES
from fogl.data.prepared import PreparedDataset, pad_rectangles
from fogl.experiments import CellSpec, Datasets, build_run
from fogl.experiments.settings import Settings
from fogl.federated.training import TrainConfig
from fogl.grasp import grasps_to_rectangles
from fogl.method.fogl import FoglConfig
from fogl.models import ModelConfig

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"
DEFAULTS = Settings.load(PARAMS, budget="sweep")
SIZE = 16
CATEGORIES = list(ROBOT_CATEGORIES[:4]) + ["home_others"]
# the tiny world: 16 px, 4 robots, narrow models, gentle augmentation, a constant learning rate
TINY = {
    "sweep_budget.size_px": SIZE,
    "model.channel_size": 4,
    "model.resnet50_input_px": SIZE,
    "model.alexnet_hidden": 64,
    "partition.n_robots": 4,
    "partition.test_fraction": 0.25,
    "partition.val_fraction": 0.2,
    "train.batch_size": 4,
    "train.lr": 0.01,
    "sweep_budget.lr_decay": 1.0,
    "train.weight_decay": 0.0,
    "train.augment.rotation_deg": 30,
    "train.augment.zoom_min": 0.95,
    "train.augment.zoom_max": 1.05,
    "train.augment.shift_px": 1,
    "regressors.batch_size": 4,
    "distill.batch_size": 4,
    "distill.lr": 1e-3,
    "distill.gt_weight": 1.0,
    "server.aux_copies": 2,
}


def tiny_prepared(per_category: int = 8, seed: int = 0) -> PreparedDataset:
    rng = np.random.default_rng(seed)
    # unequal categories (like Table I), so robots take different numbers of steps at r = 1
    labels = [c for k, c in enumerate(CATEGORIES) for _ in range(per_category + 3 * k)]
    n = len(labels)
    rgb = rng.integers(0, 255, (n, 3, SIZE, SIZE), dtype=np.uint8)
    depth = rng.normal(0, 0.1, (n, 1, SIZE, SIZE)).astype(np.float32)
    rects = [
        grasps_to_rectangles(
            np.column_stack(
                [
                    rng.uniform(5, 11, k),
                    rng.uniform(5, 11, k),
                    rng.uniform(-1.5, 1.5, k),
                    rng.uniform(4, 7, k),
                    rng.uniform(2, 3, k),
                ]
            )
        )
        for k in rng.integers(1, 4, n)
    ]
    index = [
        {"image_id": i, "object_name": "x", "category": labels[i], "large_category": "home"}
        for i in range(n)
    ]
    return PreparedDataset(rgb, depth, pad_rectangles(rects), index, {})


def tiny_settings(**overrides) -> Settings:
    """The repository's params.yaml (the one source of defaults) shrunk to the tiny world, with
    ``overrides`` (dotted key -> value) on top."""
    return Settings.load(PARAMS, {**TINY, **overrides}, budget="sweep")


def tiny_env(
    model="grconvnet",
    r=1.0,
    optimizer="sgd",
    momentum=0.9,
    epochs=1,
    scenario="none",
    seed=0,
    distill_steps=2,
    precision="float32",
    dropout=0.0,
    device="cpu",
):
    """(environment, start model) of a tiny run, built like every run (build_run)."""
    settings = tiny_settings(
        **{
            "train.optimizer": optimizer,
            "train.momentum": momentum,
            "sweep_budget.local_epochs": epochs,
            "train.precision": precision,
            "regressors.local_epochs": epochs,
            "distill.steps": distill_steps,
            "model.dropout": dropout,
            "compute.device": device,
        }
    )
    prepared = tiny_prepared()
    run = build_run(
        CellSpec("fedavg", r, scenario=scenario, backbone=model, seed=seed),
        settings,
        Datasets(prepared, prepared),
    )
    return run.env, run.start


def model_config(name: str, image_size: int, **fields) -> ModelConfig:
    """params.yaml's model section for backbone ``name`` at ``image_size`` px, ``fields``
    changed."""
    return replace(DEFAULTS.model, name=name, image_size=image_size, **fields)


def train_config(**fields) -> TrainConfig:
    """params.yaml's training settings with ``fields`` changed."""
    return replace(DEFAULTS.train, **fields)


def fogl_config(**fields) -> FoglConfig:
    """params.yaml's FOGL settings with ``fields`` changed."""
    return replace(DEFAULTS.fogl, **fields)
