"""A robot whose training labels are randomised is eliminated by Step 1 at the default beta, on
synthetic benchmark images. Its validation set stays clean: that is what lets the cross-evaluation
see that the other robots' models do better on its own data (eq. (2) needs exactly that)."""

import numpy as np
import pytest

from fogl.data.categories import ROBOT_CATEGORIES
from fogl.data.partition import make_partition
from fogl.data.prepared import PreparedDataset, pad_rectangles, prepare_image
from fogl.data.synthetic import default_cornell_plan, render_cornell_image
from fogl.federated.algorithms import make_strategy
from fogl.federated.data import GraspData
from fogl.federated.environment import Schedule, build_environment, initial_state
from fogl.federated.training import local_train
from fogl.grasp import grasps_to_rectangles
from fogl.method.fogl import run_fogl

from ..tiny import fogl_config, model_config, train_config

pytestmark = pytest.mark.slow
CATEGORIES = ["bottle", "box", "fruits", "snack", "electronics", "can"]
FAULTY = 3


def synthetic_prepared(per_category=18):
    plans = [p for p in default_cornell_plan(0, 4) if p.category in CATEGORIES]
    chosen = [p for c in CATEGORIES for p in [q for q in plans if q.category == c][:per_category]]
    rgb, depth, rects, index = [], [], [], []
    for p in chosen:
        img = render_cornell_image(p, seed=0)
        a, b, r = prepare_image(img["rgb"], img["depth"], img["positives"], 240, 32)
        rgb.append(a), depth.append(b), rects.append(r)
        index.append(
            {
                "image_id": p.image_id,
                "object_name": p.object_name,
                "category": p.category,
                "large_category": "home",
            }
        )
    return PreparedDataset(np.stack(rgb), np.stack(depth), pad_rectangles(rects), index, {})


def test_robot_with_random_labels_is_eliminated():
    prepared = synthetic_prepared()
    order = [c for c in ROBOT_CATEGORIES if c in CATEGORIES]
    part = make_partition(prepared.categories, len(order), order, 0.0, 0.15, 0.3, seed=0)
    cfg = train_config(epochs=2, batch_size=2, optimizer="adam", lr=2e-3, lr_decay=1.0)
    mc = model_config("grconvnet", 32, channel_size=8)
    env = build_environment(prepared, part, mc, cfg, seed=0)
    # a working starting model: central training on the healthy robots' data
    pool = GraspData.concat([r.train_data for r in env.robots])
    start = local_train(
        env.model, initial_state(mc, 0), pool, cfg, np.random.default_rng(0), epochs=12
    ).state
    faulty = env.robots[FAULTY]
    rng = np.random.default_rng(1)
    n, g = faulty.train_data.rectangles.shape[:2]
    random = np.column_stack(
        [
            rng.uniform(2, 30, n * g),
            rng.uniform(2, 30, n * g),
            rng.uniform(-1.5, 1.5, n * g),
            rng.uniform(4, 12, n * g),
            rng.uniform(2, 6, n * g),
        ]
    )
    faulty.train_data.rectangles = (
        grasps_to_rectangles(random).reshape(n, g, 4, 2).astype(np.float32)
    )
    res = run_fogl(
        make_strategy("fedavg"), fogl_config(step1_max_rounds=3, gamma=3), env, start, Schedule(3)
    )
    assert FAULTY in res.eliminated
    # The faulty robot is eliminated in every round, and its own model is the worst on its own
    # validation set. Which healthy robots a single round also eliminates is noise here: a healthy
    # robot's validation set holds 4-5 images (one image = 20-25 points against beta = 10), so
    # that set changes with the float rounding of the machine and is not asserted.
    assert all(FAULTY in r.eliminated for r in res.step1)
    assert all(r.bandwidth > 0 for r in res.step1)  # the estimate never collapses
    own = np.mean([np.diag(r.matrix) for r in res.step1], axis=0)  # (robots,) percent
    assert own[FAULTY] < np.delete(own, FAULTY).min()
