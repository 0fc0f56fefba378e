"""How central training generalises on a benchmark, in the terms published facts about real grasp
detectors use: image-wise (new views of the training objects), held-out objects (Cornell objects
never seen, every category still in training) and leave-one-category-out (a category never seen).

The images are the robots' pool of the seed's partition (the server's ``others`` set is never
used); where the benchmark has held-out views, each split scores the held-out views of its test
objects too. An *object* is a Cornell object, named in the index's ``object_name``: the synthetic
generator cuts each into several same-name instances (:func:`fogl.data.synthetic.plan_cornell`),
so holding out an instance would still train on a copy of the object.

Every split trains one model centrally from the seed's start model with the Oracle's schedule
(:func:`fogl.federated.baselines.train_oracle`: the budget's rounds, the learning rate
decayed every round, one optimiser throughout) and scores it once at the end. Its number of
optimiser steps can be held to another split's (:func:`train_central`): the held-out-object and
leave-one-category-out splits train on fewer images than image-wise, and at a fixed number of
epochs would also train for fewer steps.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..federated.baselines import _STREAM_ORACLE
from ..federated.data import GraspData
from ..federated.environment import Environment, build_environment
from ..federated.evaluation import correct_from_outputs, raw_outputs
from ..federated.messages import State
from ..federated.training import TrainConfig, local_train
from .run import Datasets, partition_for, start_state
from .settings import Settings
from .spec import CellSpec

_STREAM_FOLDS = 702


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


def object_names(data) -> list[str]:
    """The Cornell object of every image of a prepared dataset (its index's ``object_name``)."""
    return [row["object_name"] for row in data.index]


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


def objects_by_category(
    rows: np.ndarray, categories: list[str], objects: list[str]
) -> dict[str, list[str]]:
    """The Cornell objects of each category among ``rows``, sorted."""
    out: dict[str, set[str]] = {}
    for i in rows:
        out.setdefault(categories[i], set()).add(objects[i])
    return {c: sorted(names) for c, names in sorted(out.items())}


def single_object_categories(
    rows: np.ndarray, categories: list[str], objects: list[str]
) -> list[str]:
    """The categories among ``rows`` with a single Cornell object: holding it out would hold out
    the category, so they stay out of the held-out-object split."""
    return [
        c for c, names in objects_by_category(rows, categories, objects).items() if len(names) < 2
    ]


def object_folds(
    pool: np.ndarray, categories: list[str], objects: list[str], k: int, seed: int
) -> dict[str, int]:
    """``{object: fold}``: the Cornell objects of every category with two or more objects dealt
    to ``k`` folds, each object in exactly one. Each category's objects, shuffled with ``seed``,
    go to consecutive folds, the count carried on from one category to the next, so the folds
    hold about equal numbers of objects and no fold holds all of a category's objects (one
    stays to train on)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM_FOLDS]))
    folds: dict[str, int] = {}
    nxt = 0
    for names in objects_by_category(pool, categories, objects).values():
        if len(names) < 2:
            continue
        for name in rng.permutation(names):
            folds[str(name)] = nxt % k
            nxt += 1
    return folds


def object_wise(
    pool: np.ndarray,
    objects: list[str],
    heldout_objects: list[str],
    folds: dict[str, int],
    fold: int,
) -> Split:
    """Fold ``fold`` of the held-out-object split: train on the pool images of every object not
    in it (the single-object categories' included), score the pool images and held-out views of
    its objects."""
    out = np.array([folds.get(objects[i]) == fold for i in pool], dtype=bool)
    return Split(
        f"objects, fold {fold}",
        pool[~out],
        pool[out],
        np.flatnonzero([folds.get(o) == fold for o in heldout_objects]),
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


def epoch_steps(n: int, batch_size: int) -> int:
    """Optimiser steps of one epoch over ``n`` images (:func:`fogl.federated.training.batches`)."""
    return 1 if n <= batch_size else -(-n // batch_size)


def round_steps(n: int, cfg: TrainConfig) -> int:
    """Optimiser steps of one Oracle round over ``n`` images: the budget's local epochs."""
    return cfg.epochs * epoch_steps(n, cfg.batch_size)


def train_central(
    env: Environment, start: State, rounds: int, steps_per_round: int
) -> tuple[State, int]:
    """The Oracle's central training on the robots' images with exactly ``steps_per_round``
    optimiser steps per round: as many whole epochs as fit, then the rest of the round's steps
    on a random subset of the images (one batch per step). At the Oracle's own steps
    (:func:`round_steps`) it is :func:`train_oracle`, step for step. Returns the final state and
    the number of steps taken."""
    model = env.model
    data = GraspData.concat([r.train_data for r in env.robots])
    cfg = env.robots[0].cfg
    epochs, rest = divmod(steps_per_round, epoch_steps(len(data), cfg.batch_size))
    state, opt_state, steps = start, None, 0
    for t in range(rounds):
        # the Oracle's stream: a split of the Oracle's images trains the Oracle
        rng = np.random.default_rng(np.random.SeedSequence([env.seed, _STREAM_ORACLE, t]))
        parts = [(data, epochs)] if epochs else []
        if rest:  # fewer steps than one epoch's, so rest * batch_size < len(data) images
            idx = np.sort(rng.choice(len(data), rest * cfg.batch_size, replace=False))
            parts.append((data.subset(idx), 1))
        for part, n_epochs in parts:
            res = local_train(
                model, state, part, cfg, rng, n_epochs, optimizer_state=opt_state, round_idx=t
            )
            state, opt_state, steps = res.state, res.optimizer_state, steps + res.n_steps
    return state, steps


@dataclass(frozen=True)
class CentralResult:
    """One central run: whether each scored image (the split's test rows, then its held-out
    views) got a correct grasp, their categories, and the optimiser steps taken."""

    correct: np.ndarray
    categories: list[str]
    n_train: int
    n_steps: int

    @property
    def accuracy(self) -> float:
        return 100.0 * float(self.correct.mean())


def central_run(
    settings: Settings,
    data: Datasets,
    split: Split,
    seed: int,
    steps_per_round: int | None = None,
) -> CentralResult:
    """One model trained centrally on ``split``'s training images from the start model of
    ``seed`` with the Oracle's schedule, ``steps_per_round`` optimiser steps a round (default:
    the Oracle's, the budget's local epochs), scored on its test images."""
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
    categories = [data.cornell.categories[int(i)] for i in split.test]
    if data.heldout is not None and len(split.heldout):
        held = GraspData.from_prepared(data.heldout, split.heldout).to(env.device)
        env = replace(env, test=GraspData.concat([env.test, held]))
        categories += [data.heldout.categories[int(i)] for i in split.heldout]
    start = start_state(CellSpec("oracle", 0.0, seed=seed), env, settings)
    if steps_per_round is None:
        steps_per_round = round_steps(len(split.train), settings.train)
    state, steps = train_central(env, start, settings.rounds, steps_per_round)
    correct = correct_from_outputs(
        env.model, raw_outputs(env.model, state, env.test.inputs), env.test
    )
    return CentralResult(np.asarray(correct, dtype=bool), categories, len(split.train), steps)


def central_accuracy(settings: Settings, data: Datasets, split: Split, seed: int) -> float:
    """Accuracy (%) on ``split``'s test images of one model trained centrally on its training
    images at the Oracle budget, from the start model of ``seed``."""
    return central_run(settings, data, split, seed).accuracy


def seed_partition(settings: Settings, data: Datasets, seed: int, r: float = 0.0) -> dict:
    """The seed's partition at non-IID ratio ``r`` (default: IID, the Oracle's)."""
    return partition_for(data.cornell, settings.with_seed(seed).partition, r)
