"""The calibration splits (image-wise, object-wise, leave-one-category-out) and central training
on them, on the tiny world."""

import numpy as np

from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.calibration import (
    central_accuracy,
    image_wise,
    leave_category_out,
    object_wise,
    pool_rows,
    seed_partition,
)

from .tiny import tiny_prepared, tiny_settings

SETTINGS = tiny_settings(**{"train.rounds": 2, "train.local_epochs": 1, "fogl.step1_max_rounds": 1})
PREPARED = tiny_prepared(per_category=8)
CATS = PREPARED.categories
# two object instances per category, four images each
INSTANCES = np.array([i // 4 for i in range(len(PREPARED))])


def test_object_wise_holds_out_instances_and_keeps_every_category():
    partition = seed_partition(SETTINGS, Datasets(PREPARED), 0)
    pool = pool_rows(partition)
    held_views = np.repeat(np.unique(INSTANCES), 2)  # two held-out views per instance
    split = object_wise(pool, CATS, INSTANCES, held_views, 0.2, seed=0)
    train_inst, test_inst = set(INSTANCES[split.train]), set(INSTANCES[split.test])
    assert train_inst and test_inst and not train_inst & test_inst
    assert {CATS[i] for i in split.train} == {CATS[i] for i in pool}  # every category trains
    assert sorted(np.concatenate([split.train, split.test])) == sorted(pool)
    assert set(held_views[split.heldout]) == test_inst
    again = object_wise(pool, CATS, INSTANCES, held_views, 0.2, seed=0)
    assert np.array_equal(again.test, split.test)
    other = object_wise(pool, CATS, INSTANCES, held_views, 0.2, seed=1)
    assert not np.array_equal(other.test, split.test)


def test_leave_category_out_never_trains_on_it():
    partition = seed_partition(SETTINGS, Datasets(PREPARED), 0)
    pool = pool_rows(partition)
    category = CATS[int(pool[0])]
    split = leave_category_out(pool, CATS, [category, "x", category], category)
    assert all(CATS[i] != category for i in split.train)
    assert split.test.size and all(CATS[i] == category for i in split.test)
    assert list(split.heldout) == [0, 2]


def test_image_wise_central_training_is_the_oracle_cell():
    data = Datasets(PREPARED)
    partition = seed_partition(SETTINGS, data, 1)
    got = central_accuracy(SETTINGS, data, image_wise(partition, 0), seed=1)
    oracle = run_cell(CellSpec("oracle", 0.0, seed=1), SETTINGS, data)
    assert got == oracle.accuracy
    # held-out views are scored with the split
    heldout = tiny_prepared(per_category=2, seed=9)
    both = Datasets(PREPARED, None, heldout)
    split = image_wise(partition, len(heldout))
    assert 0.0 <= central_accuracy(SETTINGS, both, split, seed=1) <= 100.0
