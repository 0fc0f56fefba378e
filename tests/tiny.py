"""A tiny in-memory world for fast simulator tests (16 px images, 4 robots)."""

from __future__ import annotations

import numpy as np

from fogl.data.augment import AugmentConfig
from fogl.data.categories import ROBOT_CATEGORIES
from fogl.data.partition import make_partition
from fogl.data.prepared import PreparedDataset, pad_rectangles
from fogl.experiment import build_environment, initial_state
from fogl.federated.server import DistillConfig
from fogl.federated.training import TrainConfig
from fogl.grasp import grasps_to_rectangles
from fogl.models import ModelConfig

SIZE = 16
CATEGORIES = list(ROBOT_CATEGORIES[:4]) + ["home_others"]


def tiny_prepared(per_category: int = 8, seed: int = 0) -> PreparedDataset:
    rng = np.random.default_rng(seed)
    # unequal categories (like Table I), so robots take different numbers of steps at r = 1
    labels = [c for k, c in enumerate(CATEGORIES) for _ in range(per_category + 3 * k)]
    n = len(labels)
    rgb = rng.integers(0, 255, (n, 3, SIZE, SIZE), dtype=np.uint8)
    depth = rng.normal(0, 0.1, (n, 1, SIZE, SIZE)).astype(np.float32)
    rects = [grasps_to_rectangles(np.column_stack([rng.uniform(5, 11, k), rng.uniform(5, 11, k), rng.uniform(-1.5, 1.5, k), rng.uniform(4, 7, k), rng.uniform(2, 3, k)])) for k in rng.integers(1, 4, n)]
    index = [{"image_id": i, "object_name": "x", "category": labels[i], "large_category": "home"} for i in range(n)]
    return PreparedDataset(rgb, depth, pad_rectangles(rects), index, {})


def tiny_env(model="grconvnet", r=1.0, optimizer="sgd", momentum=0.9, epochs=1, scenario="none", seed=0, distill_steps=2, precision="float32"):
    prepared = tiny_prepared()
    part = make_partition(prepared.categories, 4, ROBOT_CATEGORIES, r, 0.25, 0.2, seed)
    tc = TrainConfig(epochs, 4, optimizer, 0.01, momentum, 0.0, AugmentConfig(30, 0.95, 1.05, 1), precision=precision)
    mc = ModelConfig(model, SIZE, channel_size=4, resnet50_input_px=SIZE, alexnet_hidden=64)
    env = build_environment(prepared, part, mc, tc, seed, scenario=scenario, jacquard=prepared, distill_cfg=DistillConfig(distill_steps, 4, 1e-3, 1.0), aux_copies=2)
    return env, initial_state(mc, seed)
