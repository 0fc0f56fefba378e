"""How central training generalises on a benchmark, in the terms published facts about real grasp
detectors use: image-wise (new views of the training objects), object-wise (object instances
never seen, every category still in training) and leave-one-category-out (a category never
seen), plus the single-category transfer matrix.

Every split trains one model centrally at the Oracle budget (:func:`train_oracle`, ``rounds x
local_epochs`` epochs, the same learning-rate schedule) from the seed's start model and scores it
once at the end. The images are the robots' pool of the seed's partition (the server's
``others`` set is never used); where the benchmark has held-out views, each split scores the
held-out views of its test objects too.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..federated.baselines import train_oracle
from ..federated.data import GraspData
from ..federated.environment import Schedule, build_environment
from ..federated.evaluation import accuracy
from .run import Datasets, partition_for, start_state
from .settings import Settings
from .spec import CellSpec

_STREAM_OBJECTS = 701


@dataclass(frozen=True)
class Split:
    """One train / test split: rows of the Cornell set to train on and to score, and rows of the
    held-out views to score."""

    name: str
    train: np.ndarray
    test: np.ndarray
    heldout: np.ndarray


def pool_rows(partition: dict) -> np.ndarray:
    """Every row the robots and the test split hold (the server's set left out)."""
    rows = list(partition["test"])
    for r in partition["robots"]:
        rows += r["train"] + r["validation"]
    return np.array(sorted(rows), dtype=np.int64)


def image_wise(partition: dict, n_heldout: int) -> Split:
    """The Oracle's split: the robots' training images (in the Oracle's order, robot by robot),
    scored on the test split and every held-out view."""
    train = [i for r in partition["robots"] for i in r["train"]]
    return Split(
        "image-wise",
        np.array(train, dtype=np.int64),
        np.array(partition["test"], dtype=np.int64),
        np.arange(n_heldout),
    )


def object_wise(
    pool: np.ndarray,
    categories: list[str],
    instances: np.ndarray,
    heldout_instances: np.ndarray,
    fraction: float,
    seed: int,
) -> Split:
    """Hold out about ``fraction`` of each category's object instances (at least one, and at
    least one left for training): train on the pool images of the others, score the pool images
    and held-out views of the held-out ones."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM_OBJECTS]))
    held: set[int] = set()
    for category in sorted({categories[i] for i in pool}):
        ids = sorted({int(instances[i]) for i in pool if categories[i] == category})
        if len(ids) < 2:
            continue
        k = min(len(ids) - 1, max(1, round(fraction * len(ids))))
        held |= {int(x) for x in rng.choice(ids, size=k, replace=False)}
    out = np.array([int(instances[i]) in held for i in pool])
    return Split(
        "object-wise",
        pool[~out],
        pool[out],
        np.flatnonzero([int(x) in held for x in heldout_instances]),
    )


def leave_category_out(
    pool: np.ndarray, categories: list[str], heldout_categories: list[str], category: str
) -> Split:
    """Train on every other category's pool images; score ``category``'s pool images and held-out
    views."""
    mine = np.array([categories[i] == category for i in pool])
    return Split(
        f"without {category}",
        pool[~mine],
        pool[mine],
        np.flatnonzero([c == category for c in heldout_categories]),
    )


def central_accuracy(settings: Settings, data: Datasets, split: Split, seed: int) -> float:
    """Accuracy (%) on ``split``'s test images of one model trained centrally on its training
    images at the Oracle budget, from the start model of ``seed``."""
    settings = settings.with_seed(seed)
    partition = {
        "robots": [
            {"robot": 0, "train": split.train.tolist(), "validation": [], "dominant_category": "-"}
        ],
        "test": split.test.tolist(),
        "auxiliary": [],
    }
    env = build_environment(
        data.cornell,
        partition,
        settings.model,
        settings.train,
        seed,
        "none",
        device=settings.device,
    )
    if data.heldout is not None and len(split.heldout):
        held = GraspData.from_prepared(data.heldout, split.heldout)
        env = replace(env, test=GraspData.concat([env.test, held]))
    start = start_state(CellSpec("oracle", 0.0, seed=seed), env, settings)
    res = train_oracle(env, start, Schedule(settings.rounds, evaluate_every=0))
    return accuracy(env.model, res.state, env.test)


def seed_partition(settings: Settings, data: Datasets, seed: int) -> dict:
    """The seed's IID partition (the Oracle's)."""
    return partition_for(data.cornell, settings.with_seed(seed).partition, 0.0)
