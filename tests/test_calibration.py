"""The calibration study on the tiny world: the splits (image-wise, held-out objects,
leave-one-category-out), central training at a fixed number of steps, the transfer matrix on
unseen objects, the targets' wording, the federated targets' verdicts, the A/A spread and the
seeds' power, and the report."""

import json
import math

import numpy as np
import pytest

from fogl.data.prepared import PreparedDataset
from fogl.errors import ConfigError
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.central import (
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
from fogl.reporting.claims import slope_over_r
from fogl.reporting.intervals import Interval, Within, mean_ci
from fogl.studies.calibration import (
    FAMILY_SIZE,
    PAPER_TABLE_II,
    STEPS,
    TARGETS,
    AtLeast,
    ReportPaths,
    StudyData,
    aa_summary,
    federated_statistics,
    interval_text,
    paper_figures,
    power_row,
    power_table,
    reading,
    run_study,
    target_reading,
    write_report,
)

from .tiny import CATEGORIES, tiny_prepared, tiny_settings

SETTINGS = tiny_settings(**{"sweep_budget.rounds": 2, "sweep_budget.local_epochs": 1})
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
        StudyData(SETTINGS, DATA, 10, 1).folds(0)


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
    assert StudyData(SETTINGS, data, 2, 1).run(("image", 1))["correct"].mean() * 100 == got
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
    study = StudyData(SETTINGS, DATA, 2, 1)
    per_seed, single = run_study(study, (0, 1), workers=1)
    assert single == [CATEGORIES[0]]
    paths = ReportPaths(tmp_path / "c.md", tmp_path / "c.json", tmp_path / "f" / "t.png")
    text = write_report(per_seed, paths, 7, 2, SETTINGS, 0.1, "test machine", single)
    assert "generator seed 7" in text and "`dvc repro studies/dvc.yaml:calibration`" in text
    assert "no image of the tables, their test images included, is trained on or scored" in text
    for published in ("96.0 vs 96.1", "94.4 vs 91.0", "97.7"):
        assert published in text
    # the paper's figures used, each named; everything else said to be held out
    for published in ("98.87", "92.16", "84.67", "69.12", "54.96", "54.35", "52.33"):
        assert published in text
    assert "every FOGL and FOGL-l row, FedProx, FedNova, FedDistill and FedDF" in text
    assert "Tables III-VI) is held out" in text
    assert "within ±4" in text and "Checked: every split of every seed took them" in text
    assert "## Seeds and power" in text and f"m = {FAMILY_SIZE} claims" in text
    record = json.loads(paths.json.read_text())
    assert record["steps_held_fixed"] and record["generate_seed"] == 7
    assert [t["figure"] for t in record["targets"]] == [
        "image_wise",
        "object_gap",
        "fedavg_minus_oracle",
        "skew_drop",
        "fedavg_slope",
        "ensemble_minus_fedavg",
    ]
    assert record["power"]["family_size"] == FAMILY_SIZE
    assert [row["n"] for row in record["power"]["table"]] == [3, 4, 5, 6, 8, 10]
    for p in record["per_seed"]:
        assert p["object_gap"] == pytest.approx(
            p["image_wise_object_categories"] - p["object_wise"]
        )
        # leave-one-category-out is read against the image-wise model of its own, short schedule
        assert p["category_gap"] == pytest.approx(p["image_wise_short"] - p["leave_category_out"])
        steps = p["n_steps"]
        assert steps["image_short"] * SETTINGS.rounds == steps["image"]  # 1 of 2 rounds
        assert set(steps["category"]) == {steps["image_short"]}
        assert p["object_categories"] == list(CATEGORIES[1:4])
        assert len(p["transfer_matrix"]) == 3
        # the federated figures, paired within the seed
        assert p["fedavg_minus_oracle"] == pytest.approx(p["fedavg:IID"] - p["image_wise"])
        assert p["skew_drop"] == pytest.approx(p["fedavg:IID"] - p["fedavg:r=1.0"])
        assert p["aa:r=1.0"] == pytest.approx(p["fedavg_replica:r=1.0"] - p["fedavg:r=1.0"])
        # the cells score what the image-wise model scores: the test split and every view
        assert p["n_test_cells"] == p["n_test"]["image"]
    assert paths.figure.is_file()


def test_the_federated_cells_are_the_tables_cells():
    """A federated task runs the same cell as a table stage would (kept in a cell cache where
    the study has one)."""
    from fogl.studies.calibration import _cell

    study = StudyData(SETTINGS, DATA, 2, 1)
    got = _cell(study, 0, "fedavg", 1.0, 1)
    cell = run_cell(CellSpec("fedavg", 1.0, seed=0, replica=1), SETTINGS, DATA)
    assert got["accuracy"] == cell.accuracy and got["n_test"] == cell.n_test


# ---------------------------------------------------------------- the federated targets


def _target(figure):
    return next(t for t in TARGETS if t.figure == figure)


def _ivs(per_seed: dict[str, list[float]]) -> dict[str, Interval]:
    return {k: mean_ci(v) for k, v in per_seed.items()}


@pytest.mark.parametrize(
    ("figure", "values", "verdict"),
    [
        ("fedavg_minus_oracle", [-5.0, -5.5, -6.0], "met"),  # the interval above -8
        ("fedavg_minus_oracle", [-2.0, -8.0, -11.0], "met by the mean only"),
        ("fedavg_minus_oracle", [-9.0, -10.0, -11.0], "not met"),
        ("skew_drop", [35.0, 38.0, 41.0], "met"),
        ("skew_drop", [20.0, 28.0, 35.0], "met by the mean only"),
        ("skew_drop", [5.0, 4.0, 6.0], "not met"),
        ("ensemble_minus_fedavg", [-2.0, -1.0, -3.0], "met"),  # within ±10, both ways
        ("ensemble_minus_fedavg", [-4.0, -9.0, -14.0], "met by the mean only"),
        ("ensemble_minus_fedavg", [12.0, 14.0, 13.0], "not met"),
        ("ensemble_minus_fedavg", [-12.0, -14.0, -13.0], "not met"),
        ("image_wise", [95.0, 96.0, 97.0], "met"),
        ("image_wise", [85.0, 92.0, 97.0], "met by the mean only"),
    ],
)
def test_a_federated_target_reads_with_its_interval(figure, values, verdict):
    assert target_reading(_target(figure), _ivs({figure: values})) == verdict


def _fall(fedavg_per_seed: list[list[float]]) -> dict[str, Interval]:
    """The slope and step intervals of per-seed FedAvg rows (one per seed, 5 columns)."""
    stats = [federated_statistics(row, 50.0, 90.0) for row in fedavg_per_seed]
    keys = ["fedavg_slope", *STEPS]
    return _ivs({k: [s[k] for s in stats] for k in keys})


def test_the_slope_is_least_squares_over_r():
    ys = [92.16, 84.67, 69.12, 54.96, 54.35]
    assert slope_over_r(ys) == pytest.approx(np.polyfit([0, 0.25, 0.5, 0.75, 1], ys, 1)[0])
    paper = paper_figures()
    assert paper["fedavg_slope"] == pytest.approx(-26.3325 / 0.625)
    assert paper["skew_drop"] == pytest.approx(37.81)
    assert paper["fedavg_minus_oracle"] == pytest.approx(-6.71)
    assert paper["ensemble_minus_fedavg"] == pytest.approx(-2.02)
    assert [paper[k] for k in STEPS] == pytest.approx([-7.49, -15.55, -14.16, -0.61])
    # the paper's own figures meet every federated target it stands for
    for t in TARGETS[2:]:
        assert t.rule.holds_at(paper[t.figure]), t.figure


def test_fedavg_falling_over_r_reads_its_slope_and_every_step():
    target = _target("fedavg_slope")
    falling = [[90, 80, 70, 60, 50], [88, 79, 71, 58, 52], [91, 82, 69, 61, 49]]
    assert target_reading(target, _fall(falling)) == "met"
    # falls by the mean, but one seed rises: the slope's interval reaches 0
    noisy = [[90, 80, 70, 60, 50], [60, 62, 64, 66, 68], [91, 82, 69, 61, 49]]
    assert target_reading(target, _fall(noisy)) == "met by the mean only"
    # a step that rises in every seed: its interval lies wholly above 0, so not met, although
    # the slope is well below 0
    rise = [[90, 70, 50, 30, 40], [91, 70, 51, 30, 41], [89, 71, 49, 31, 39]]
    ivs = _fall(rise)
    assert ivs["fedavg_slope"].high < 0 and ivs[STEPS[-1]].low > 0
    assert target_reading(target, ivs) == "not met"
    # a rise within the noise (its interval straddles 0) does not veto
    wobble = [[90, 80, 70, 60, 62], [88, 79, 71, 58, 55], [91, 82, 69, 61, 63]]
    ivs = _fall(wobble)
    assert ivs[STEPS[-1]].mean > 0 and ivs[STEPS[-1]].low < 0
    assert target_reading(target, ivs) == "met"
    rising = [[50, 60, 70, 80, 90], [52, 58, 71, 79, 88], [49, 61, 69, 82, 91]]
    assert target_reading(target, _fall(rising)) == "not met"


def test_the_published_figures_are_the_papers_table_ii():
    from fogl.reporting.tables import load_paper

    paper = load_paper()
    for (row, col), value in PAPER_TABLE_II.items():
        assert paper[(2, row, col)] == value, (row, col)


# ---------------------------------------------------------------- seeds and power


def test_the_power_table_known_answers():
    from scipy import stats

    from fogl.reporting.claims import CLAIMS, check_claims
    from fogl.reporting.tables import load_paper

    # m: the claims' family, as check_claims counts it for Holm
    paper = load_paper()
    rows = check_claims(paper, {0: paper})
    assert FAMILY_SIZE == sum(r["family"] for r in rows) == sum(not c.aa for c in CLAIMS)
    assert {r["holm_m"] for r in rows if r["family"]} == {FAMILY_SIZE}
    sd = 3.0
    for n in (3, 4, 5, 6, 8, 10):
        row = power_row(sd, n)
        assert row["t"] == pytest.approx(stats.t.isf(0.025, n - 1))
        assert row["t_holm"] == pytest.approx(stats.t.isf(0.025 / FAMILY_SIZE, n - 1))
        assert row["per_claim"] == pytest.approx(stats.t.isf(0.025, n - 1) * sd / math.sqrt(n))
        assert row["holm"] == pytest.approx(
            stats.t.isf(0.025 / FAMILY_SIZE, n - 1) * sd / math.sqrt(n)
        )
    assert power_row(sd, 3)["per_claim"] == pytest.approx(4.302653 * 3 / math.sqrt(3), rel=1e-6)
    # more seeds settle smaller effects
    table = power_table({"a": sd})
    effects = [row["a"]["holm"] for row in table]
    assert effects == sorted(effects, reverse=True)
    # no spread measured: nothing settled
    assert math.isnan(power_row(0.0, 5)["per_claim"])


def test_the_aa_spread_per_column_and_pooled():
    per_seed = [
        {"seed": 0, "aa:IID": 1.0, "aa:r=1.0": -2.0},
        {"seed": 1, "aa:IID": -1.0, "aa:r=1.0": 2.0},
        {"seed": 2, "aa:IID": 0.0, "aa:r=1.0": 0.0},
    ]
    aa = aa_summary(per_seed)
    assert aa["IID"]["sd"] == pytest.approx(1.0) and aa["r=1.0"]["sd"] == pytest.approx(2.0)
    assert aa["IID"]["mean"] == pytest.approx(0.0) and aa["IID"]["reading"] == "inconclusive"
    assert aa["pooled_sd"] == pytest.approx(math.sqrt((1.0 + 4.0) / 2))
    assert aa["IID"]["per_seed"] == {"0": 1.0, "1": -1.0, "2": 0.0}
    # a decisive A/A difference reads as such (a 5% event, or intervals too narrow)
    shifted = [dict(p, **{"aa:IID": p["aa:IID"] + 10}) for p in per_seed]
    assert aa_summary(shifted)["IID"]["reading"] == "above 0"


def test_a_lone_robot_with_nothing_left_to_train_on_scores_nothing_in_that_fold():
    lone = seed_partition(SETTINGS, DATA, 0, r=1.0)
    folds = object_folds(pool_rows(lone), CATS, OBJECTS, 2, seed=0)
    first = CATEGORIES[1]
    # every object of the first robot category in fold 0: its robot keeps no training image
    folds = {
        o: 0 if any(OBJECTS[i] == o and CATS[i] == first for i in range(len(CATS))) else f
        for o, f in folds.items()
    }
    out = unseen_transfer(SETTINGS, DATA, 0, OBJECTS, HELD_OBJECTS, folds, 0)
    correct, n = np.array(out["correct"]), np.array(out["scored"])
    row = out["names"].index(first)
    assert (correct[row] == 0).all() and (n[row] == 0).all()  # no model, nothing scored
    others = [k for k in range(len(n)) if k != row]
    assert n[others].sum() > 0 and (correct <= n).all()
