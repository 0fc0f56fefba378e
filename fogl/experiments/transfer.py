"""The cross-category transfer matrix: one model per category (a lone robot at r = 1, trained
with the cells' schedule), scored on every category's images. A benchmark whose categories
matter scores high on the diagonal and lower off it, while one model on all categories does
well.

:func:`unseen_transfer` scores both the diagonal and the rest on objects no lone robot trained
on (one fold of :func:`fogl.experiments.central.object_folds`), so "own category vs others"
compares category novelty alone; :func:`transfer_matrix` scores every robot on a given test set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..federated.baselines import train_ensemble
from ..federated.data import GraspData
from ..federated.environment import Environment, Schedule, build_environment
from ..federated.evaluation import correct_from_outputs, raw_outputs
from ..federated.messages import State
from ..models import GraspModel
from .central import pool_rows, seed_partition
from .run import Datasets, start_state
from .settings import Settings
from .spec import CellSpec


def lone_models(env: Environment, start: State, rounds: int, progress=None) -> list[State]:
    """Each robot's model trained on its shard alone as the cells' robots train: ``rounds``
    rounds of the budget's local epochs, the learning rate decayed every round, its
    optimiser restarted every round (the local Ensemble's robots, :func:`train_ensemble`)."""
    states, _ = train_ensemble(env, start, Schedule(rounds, evaluate_every=0), progress)
    return states


def transfer_counts(
    model: GraspModel,
    states: list[State],
    test: GraspData,
    test_categories: list[str],
    names: list[str],
) -> tuple[np.ndarray, np.ndarray]:
    """``(correct, scored)``: ``correct[a, b]`` test images of category ``names[b]`` the model
    ``states[a]`` grasps correctly, ``scored[b]`` how many there are."""
    columns = [np.array([c == name for c in test_categories], dtype=bool) for name in names]
    correct = np.zeros((len(states), len(names)), dtype=np.int64)
    for a, state in enumerate(states):
        ok = correct_from_outputs(model, raw_outputs(model, state, test.inputs), test)
        correct[a] = [int(ok[col].sum()) for col in columns]
    return correct, np.array([int(col.sum()) for col in columns], dtype=np.int64)


def accuracy_matrix(correct: np.ndarray, scored: np.ndarray) -> np.ndarray:
    """Accuracy (%) per cell; NaN in a column without test images."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(scored > 0, 100.0 * correct / np.maximum(scored, 1), np.nan)


def transfer_matrix(
    env: Environment, start: State, test_categories: list[str], rounds: int, progress=None
) -> tuple[np.ndarray, list[str]]:
    """``T[a, b]``: accuracy (%) on category b's images of ``env.test`` of robot a's lone model
    (:func:`lone_models`; rows and columns in robot order)."""
    names = [r.dominant for r in env.robots]
    states = lone_models(env, start, rounds, progress)
    correct, scored = transfer_counts(env.model, states, env.test, test_categories, names)
    return accuracy_matrix(correct, scored), names


@dataclass(frozen=True)
class TransferSplit:
    """The lone robots of one fold: each robot's shard of the r = 1 partition without the fold's
    objects (robots of a category with a single object left out), and the images scored: the
    pool images and held-out views of the fold's objects of those categories."""

    names: list[str]  # the robots' categories, in robot order
    robots: list[dict]  # partition entries (robot, train, validation, dominant_category)
    test: np.ndarray  # Cornell rows
    heldout: np.ndarray  # rows of the held-out views


def transfer_split(
    lone: dict,
    categories: list[str],
    objects: list[str],
    heldout_categories: list[str],
    heldout_objects: list[str],
    folds: dict[str, int],
    fold: int,
) -> TransferSplit:
    """Fold ``fold`` of the unseen-object transfer on the r = 1 partition ``lone``: ``folds``
    (``{object: fold}``) names only objects of categories with two or more objects."""
    with_folds = {categories[i] for i in pool_rows(lone) if objects[i] in folds}
    robots = [
        {
            "robot": r["robot"],
            "train": [i for i in r["train"] if folds.get(objects[i]) != fold],
            "validation": [],
            "dominant_category": r["dominant_category"],
        }
        for r in lone["robots"]
        if r["dominant_category"] in with_folds
    ]
    names = [r["dominant_category"] for r in robots]
    scored = set(names)
    test = [i for i in pool_rows(lone) if folds.get(objects[i]) == fold and categories[i] in scored]
    heldout = [
        j
        for j, (c, o) in enumerate(zip(heldout_categories, heldout_objects))
        if folds.get(o) == fold and c in scored
    ]
    return TransferSplit(
        names, robots, np.array(test, dtype=np.int64), np.array(heldout, dtype=np.int64)
    )


def unseen_transfer(
    settings: Settings,
    data: Datasets,
    seed: int,
    objects: list[str],
    heldout_objects: list[str],
    folds: dict[str, int],
    fold: int,
) -> dict:
    """Fold ``fold`` of the transfer matrix on unseen objects for ``seed``: ``names``, and per
    lone model and category the images ``correct`` and ``scored`` (``(robots, robots)`` each, to
    pool over the folds; a row is all zeros where its robot had nothing to train on)."""
    settings = settings.with_seed(seed)
    cats = data.cornell.categories
    held_cats = data.heldout.categories if data.heldout is not None else []
    split = transfer_split(
        seed_partition(settings, data, seed, r=1.0),
        cats,
        objects,
        held_cats,
        heldout_objects,
        folds,
        fold,
    )
    # a robot whose shard holds only the fold's objects has nothing left to train on: it has no
    # model in this fold, and its row scores nothing (the folds pool per row and column)
    trained = [k for k, r in enumerate(split.robots) if r["train"]]
    robots = [split.robots[k] for k in trained]
    n = len(split.names)
    correct, scored = np.zeros((n, n), dtype=np.int64), np.zeros((n, n), dtype=np.int64)
    if not trained:
        return {"names": split.names, "correct": correct.tolist(), "scored": scored.tolist()}
    partition = {"robots": robots, "test": split.test.tolist(), "auxiliary": []}
    env = build_environment(
        data.cornell,
        partition,
        settings.model,
        settings.train,
        seed,
        "none",
        device=settings.device,
    )
    test, test_cats = env.test, [cats[int(i)] for i in split.test]
    if data.heldout is not None and len(split.heldout):
        held = GraspData.from_prepared(data.heldout, split.heldout).to(env.device)
        test = GraspData.concat([test, held])
        test_cats += [held_cats[int(j)] for j in split.heldout]
    start = start_state(CellSpec("ensemble", 1.0, seed=seed), env, settings)
    states = lone_models(env, start, settings.rounds)
    c, per_column = transfer_counts(env.model, states, test, test_cats, split.names)
    correct[trained], scored[trained] = c, per_column
    return {"names": split.names, "correct": correct.tolist(), "scored": scored.tolist()}
