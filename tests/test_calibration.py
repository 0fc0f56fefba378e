"""The calibration study on the tiny world: the splits (image-wise, held-out objects,
leave-one-category-out), central training at a fixed number of steps, the transfer matrix on
unseen objects, the targets' wording and the report."""

import json
import math

import numpy as np
import pytest

from fogl.data.prepared import PreparedDataset
from fogl.errors import ConfigError
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.calibration import (
    central_accuracy,
    central_run,
    image_wise,
    leave_category_out,
    object_folds,
    object_names,
    object_wise,
    pool_rows,
    round_steps,
    seed_partition,
    single_object_categories,
)
from fogl.experiments.transfer import transfer_split, unseen_transfer
from fogl.reporting.intervals import Interval, Within, mean_ci
from fogl.studies.calibration import (
    AtLeast,
    ReportPaths,
    StudyData,
    interval_text,
    reading,
    run_study,
    write_report,
)

from .tiny import CATEGORIES, tiny_prepared, tiny_settings

SETTINGS = tiny_settings(**{"train.rounds": 2, "train.local_epochs": 1, "fogl.step1_max_rounds": 1})
# objects per robot category: the first has a single object, the others 2, 3 and 4
N_OBJECTS = dict(zip(CATEGORIES, (1, 2, 3, 4, 1)))


def _with_objects(prepared: PreparedDataset, skip_others: bool = False) -> PreparedDataset:
    """``prepared`` with Cornell objects named: each category's images cut into
    ``N_OBJECTS[category]`` consecutive runs, one object each."""
    rows = [i for i, c in enumerate(prepared.categories) if not (skip_others and "others" in c)]
    index, seen = [], {}
    for i in rows:
        row = dict(prepared.index[i])
        c = row["category"]
        seen.setdefault(c, []).append(i)
        index.append(row)
    for c, members in seen.items():
        per = math.ceil(len(members) / N_OBJECTS[c])
        for j, i in enumerate(members):
            index[rows.index(i)]["object_name"] = f"{c}#{j // per}"
    r = np.array(rows)
    return PreparedDataset(prepared.rgb[r], prepared.depth[r], prepared.rectangles[r], index, {})


PREPARED = _with_objects(tiny_prepared(per_category=8))
HELDOUT = _with_objects(tiny_prepared(per_category=4, seed=9), skip_others=True)
DATA = Datasets(PREPARED, None, HELDOUT)
CATS, OBJECTS, HELD_OBJECTS = PREPARED.categories, object_names(PREPARED), object_names(HELDOUT)


def _pool(seed=0):
    return pool_rows(seed_partition(SETTINGS, DATA, seed))


def test_object_folds_hold_out_whole_objects():
    pool = _pool()
    single = CATEGORIES[0]
    assert single_object_categories(pool, CATS, OBJECTS) == [single]
    folds = object_folds(pool, CATS, OBJECTS, 3, seed=0)
    # every object of a category with two or more objects, each in exactly one fold
    multi = {OBJECTS[i] for i in pool if N_OBJECTS[CATS[i]] > 1}
    assert set(folds) == multi and set(folds.values()) == {0, 1, 2}
    tested = []
    for fold in range(3):
        split = object_wise(pool, OBJECTS, HELD_OBJECTS, folds, fold)
        train_objects = {OBJECTS[i] for i in split.train}
        test_objects = {OBJECTS[i] for i in split.test}
        assert test_objects and not train_objects & test_objects
        assert all(folds[o] == fold for o in test_objects)
        assert single not in {CATS[i] for i in split.test}  # a single-object category stays out
        assert {CATS[i] for i in split.train} == {CATS[i] for i in pool}  # every category trains
        assert sorted(np.concatenate([split.train, split.test])) == sorted(pool)
        assert {HELD_OBJECTS[j] for j in split.heldout} == test_objects & set(HELD_OBJECTS)
        tested += split.test.tolist()
    # every image of the folded objects is scored once over the folds
    assert sorted(tested) == sorted(i for i in pool if OBJECTS[i] in multi)
    assert object_folds(pool, CATS, OBJECTS, 3, seed=0) == folds
    assert any(object_folds(pool, CATS, OBJECTS, 3, seed=s) != folds for s in range(1, 6))


def test_more_folds_than_objects_is_refused():
    with pytest.raises(ConfigError, match="calibration.object_folds = 10 exceeds the 9"):
        StudyData(SETTINGS, DATA, 10).folds(0)


def test_leave_category_out_never_trains_on_it():
    pool = _pool()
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
    # the study's image-wise task: the Oracle's steps, given explicitly
    assert StudyData(SETTINGS, data, 2).run(("image", 1))["correct"].mean() * 100 == got
    # held-out views are scored with the split
    heldout = tiny_prepared(per_category=2, seed=9)
    both = Datasets(PREPARED, None, heldout)
    split = image_wise(partition, len(heldout))
    assert 0.0 <= central_accuracy(SETTINGS, both, split, seed=1) <= 100.0


def test_every_split_takes_the_image_wise_steps():
    partition = seed_partition(SETTINGS, DATA, 0)
    pool = pool_rows(partition)
    image = image_wise(partition, 0)
    steps = round_steps(len(image.train), SETTINGS.train)
    folds = object_folds(pool, CATS, OBJECTS, 2, seed=0)
    splits = [
        object_wise(pool, OBJECTS, HELD_OBJECTS, folds, 0),  # fewer images than image-wise
        leave_category_out(pool, CATS, HELDOUT.categories, CATEGORIES[3]),
        leave_category_out(pool, CATS, HELDOUT.categories, CATEGORIES[0]),  # more images
    ]
    sizes = {len(s.train) for s in splits}
    assert min(sizes) < len(image.train) < max(sizes)
    reference = central_run(SETTINGS, DATA, image, 0, steps).n_steps
    assert reference == SETTINGS.rounds * steps
    for split in splits:
        assert central_run(SETTINGS, DATA, split, 0, steps).n_steps == reference, split.name
    # at a fixed number of epochs instead, the smaller set would take fewer steps
    assert central_run(SETTINGS, DATA, splits[0], 0).n_steps < reference


def test_the_transfer_scores_unseen_objects_only():
    lone = seed_partition(SETTINGS, DATA, 0, r=1.0)
    pool = pool_rows(lone)
    folds = object_folds(pool, CATS, OBJECTS, 2, seed=0)
    scored = []
    for fold in range(2):
        split = transfer_split(lone, CATS, OBJECTS, HELDOUT.categories, HELD_OBJECTS, folds, fold)
        assert split.names == list(CATEGORIES[1:4])  # the single-object category has no row
        test_objects = {OBJECTS[i] for i in split.test}
        test_objects |= {HELD_OBJECTS[j] for j in split.heldout}
        for robot in split.robots:
            assert robot["train"], robot["dominant_category"]
            # its own category's test images included: no object it trained on is scored
            assert not {OBJECTS[i] for i in robot["train"]} & test_objects
            assert {CATS[i] for i in robot["train"]} == {robot["dominant_category"]}
        assert {CATS[i] for i in split.test} <= set(split.names)
        scored += split.test.tolist()
    assert sorted(scored) == sorted(i for i in pool if OBJECTS[i] in folds)
    out = unseen_transfer(SETTINGS, DATA, 0, OBJECTS, HELD_OBJECTS, folds, 0)
    correct, n = np.array(out["correct"]), np.array(out["scored"])
    assert correct.shape == (3, 3) and (correct <= n).all() and n.sum() > 0


def test_targets_are_two_sided_and_read_with_their_interval():
    within = Within(4.0)
    assert reading(within, Interval(-4.53, 15.50, 3)) == "not met"  # the gap is checked both ways
    assert reading(within, Interval(-3.0, 0.5, 3)) == "met"
    assert reading(within, Interval(2.0, 3.0, 3)) == "met by the mean only"
    assert reading(within, Interval(-2.0, 3.0, 3)) == "met by the mean only"
    assert reading(within, Interval(6.0, 3.0, 3)) == "not met"
    at_least = AtLeast(90.0)
    assert reading(at_least, Interval(95.0, 2.0, 3)) == "met"
    assert reading(at_least, Interval(91.0, 2.0, 3)) == "met by the mean only"
    assert reading(at_least, Interval(85.0, 2.0, 3)) == "not met"
    # an interval of zero width decides nothing
    zero = mean_ci([0.08] * 3)
    assert reading(within, zero) == "met (no spread measured)"
    assert interval_text(zero) == "0.08 (no spread measured)"
    assert reading(within, mean_ci([1.0])) == "met (one seed: no interval)"


def test_the_report_names_its_draw_splits_and_figures(tmp_path):
    study = StudyData(SETTINGS, DATA, 2)
    per_seed, single = run_study(study, (0, 1), workers=1)
    assert single == [CATEGORIES[0]]
    paths = ReportPaths(tmp_path / "c.md", tmp_path / "c.json", tmp_path / "f" / "t.png")
    text = write_report(per_seed, paths, 7, 2, SETTINGS, 0.1, "test machine", single)
    assert "generator seed 7" in text and "`dvc repro studies/dvc.yaml:calibration`" in text
    assert "no image of the tables, their test images included, is trained on or scored" in text
    for published in ("96.0 vs 96.1", "94.4 vs 91.0", "97.7"):
        assert published in text
    assert "within ±4" in text and "Checked: every split of every seed took them" in text
    record = json.loads(paths.json.read_text())
    assert record["steps_held_fixed"] and record["generate_seed"] == 7
    assert [t["figure"] for t in record["targets"]] == ["image_wise", "object_gap"]
    for p in record["per_seed"]:
        assert p["object_gap"] == pytest.approx(
            p["image_wise_object_categories"] - p["object_wise"]
        )
        assert p["object_categories"] == list(CATEGORIES[1:4])
        assert len(p["transfer_matrix"]) == 3
    assert paths.figure.is_file()
