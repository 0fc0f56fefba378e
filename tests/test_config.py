from pathlib import Path

import pytest

from fogl.config import (
    BUDGETS,
    Budget,
    Params,
    PartitionConfig,
    PrepareConfig,
    calibration_budget,
    non_iid_ratio,
    seed_list,
)
from fogl.errors import ConfigError

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"
BUDGET = {
    "seeds": [0, 1, 2],
    "size_px": 32,
    "rounds": 6,
    "local_epochs": 3,
    "lr_decay": 1.0,
    "evaluate_every": 1,
}
BASE = {
    "study_budget": BUDGET,
    "sweep_budget": {**BUDGET, "seeds": [0], "size_px": 24},
    "r": 0.5,
    "partition": {"n_robots": 20, "test_fraction": 0.2, "val_fraction": 0.1},
    "prepare": {"cornell_crop_px": 240, "jacquard_crop_px": 512},
}


def with_value(path, value):
    import copy

    d = copy.deepcopy(BASE)
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return Params(d)


def test_valid_params():
    cfg = PartitionConfig.from_params(Params(BASE), 0)
    assert cfg.n_robots == 20 and len(cfg.robot_categories) == 20


@pytest.mark.parametrize(
    "path, value, message",
    [
        (("r",), 1.5, r"r = 1.5 must be <= 1.0"),
        (("r",), -0.1, r"r = -0.1 must be >= 0.0"),
        (("r",), "high", r"r = 'high' must be of type float"),
        (("partition", "n_robots"), 0, r"partition.n_robots = 0 must be >= 1"),
        (("partition", "n_robots"), True, r"partition.n_robots = True must be of type int"),
        (
            ("partition", "n_robots"),
            1000,
            r"partition.n_robots = 1000 is more robots than the 20 categories of "
            r"partition.robot_categories",
        ),
        (("partition", "test_fraction"), 1.0, r"partition.test_fraction = 1.0 must be < 1.0"),
        (
            ("partition", "robot_categories"),
            ["bottle", "teapot"],
            r"unknown categories \['teapot'\]",
        ),
    ],
)
def test_bad_values_name_the_key(path, value, message):
    with pytest.raises(ConfigError, match=message):
        p = with_value(path, value)
        PartitionConfig.from_params(p, 0), non_iid_ratio(p)


@pytest.mark.parametrize(
    "seeds, message",
    [
        ([], r"seeds = \[\] must name a seed"),
        ([0, 0], r"seeds = \[0, 0\] must be distinct integers >= 0"),
        ([-1], r"seeds = \[-1\] must be distinct"),
        ([0, "1"], r"seeds\[1\] = '1' must be of type int"),
        (3, r"seeds = 3 must be of type list"),
    ],
)
def test_bad_seeds_name_the_key(seeds, message):
    for budget in BUDGETS:
        with pytest.raises(ConfigError, match=f"{budget}_budget.{message}"):
            Budget.from_params(with_value((f"{budget}_budget", "seeds"), seeds), budget)


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("rounds", 1, r"rounds = 1 must be >= 2"),
        ("rounds", 0, r"rounds = 0 must be >= 2"),
        ("local_epochs", 0, r"local_epochs = 0 must be >= 1"),
        ("lr_decay", 0.0, r"lr_decay = 0.0 must be > 0.0"),
        ("lr_decay", 1.5, r"lr_decay = 1.5 must be <= 1.0"),
        ("size_px", 30, r"size_px = 30 must be divisible by 4"),
        ("evaluate_every", 0, r"evaluate_every = 0 must be >= 1"),
    ],
)
def test_bad_budget_values_name_the_budget_and_key(key, value, message):
    for budget in BUDGETS:
        with pytest.raises(ConfigError, match=f"{budget}_budget.{message}"):
            Budget.from_params(with_value((f"{budget}_budget", key), value), budget)


def test_each_budget_reads_its_own_section():
    study, sweep = (Budget.from_params(Params(BASE), b) for b in BUDGETS)
    assert (study.seeds, study.size_px) == ((0, 1, 2), 32)
    assert (sweep.seeds, sweep.size_px) == ((0,), 24)
    assert PrepareConfig.from_params(Params(BASE), "sweep").size_px == 24
    assert "6 rounds x 3 local epochs at 24 px" in sweep.text()
    with pytest.raises(ValueError, match="unknown budget"):
        Budget.from_params(Params(BASE), "paper")


def test_the_calibration_budget_is_the_study_budget_over_its_own_seeds():
    p = Params({**BASE, "calibration": {"seeds": [7, 8]}})
    b = calibration_budget(p)
    assert b.seeds == (7, 8) and b.name == "study" and b.rounds == BUDGET["rounds"]
    assert "study_budget.seeds" not in p.reads  # a change to the study's seeds reruns nothing here
    assert seed_list(Params({"seeds": [3]})) == (3,)


def test_missing_key_and_section():
    with pytest.raises(ConfigError, match="missing section prepare"):
        PrepareConfig.from_params(Params({"sweep_budget": BUDGET}), "sweep")
    with pytest.raises(ConfigError, match="missing key sweep_budget.size_px"):
        PrepareConfig.from_params(Params({"prepare": {}, "sweep_budget": {}}), "sweep")


def test_load_errors(tmp_path):
    with pytest.raises(ConfigError, match="parameter file not found"):
        Params.load(tmp_path / "params.yaml")
    (tmp_path / "params.yaml").write_text("a: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        Params.load(tmp_path / "params.yaml")


def test_repository_params_are_valid():

    from fogl.config import DataConfig, GenerateConfig

    p = Params.load(PARAMS)
    from fogl.experiments.settings import Settings

    for cfg in (DataConfig, GenerateConfig):
        cfg.from_params(p)
    for budget in BUDGETS:
        PrepareConfig.from_params(p, budget)
        Settings.from_params(p, budget)


@pytest.mark.parametrize(
    "share, rounds, cap", [(0.5, 50, 25), (0.5, 6, 3), (0.5, 2, 1), (0.5, 3, 1), (0.9, 4, 3)]
)
def test_step1_cap_is_a_share_of_the_budget_and_leaves_step2_a_round(share, rounds, cap):
    from fogl.experiments.settings import Settings, step1_cap

    assert step1_cap(share, rounds) == cap < rounds
    p = Params.load(PARAMS).with_overrides(
        {"fogl.step1_max_share": share, "sweep_budget.rounds": rounds}
    )
    s = Settings.from_params(p, "sweep")
    assert s.fogl.step1_max_rounds == cap and s.for_backbone("resnet50").fogl == s.fogl
    for bad in (0.0, 1.0):
        with pytest.raises(ConfigError, match="fogl.step1_max_share"):
            Settings.from_params(p.with_overrides({"fogl.step1_max_share": bad}), "sweep")


def test_training_precision_is_checked_and_reaches_both_budgets():

    from fogl.experiments.settings import Settings

    p = Params.load(PARAMS)
    p.data["train"]["precision"] = "float16"
    with pytest.raises(
        ConfigError, match=r"train.precision = 'float16' must be one of \['float32', 'bfloat16'\]"
    ):
        Settings.from_params(p, "sweep")
    p.data["train"]["precision"] = "bfloat16"
    s = Settings.from_params(p, "sweep")
    assert s.train.precision == s.regressor_train.precision == "bfloat16"
    del p.data["train"]["precision"]  # params.yaml holds every default: a missing key is named
    with pytest.raises(ConfigError, match="missing key train.precision"):
        Settings.from_params(p, "sweep")


def test_settings_take_the_budget_shared_sections_alike():
    from fogl.experiments.settings import Settings

    p = Params.load(PARAMS)
    study, sweep = (Settings.from_params(p, b) for b in BUDGETS)
    for s, b in ((study, "study"), (sweep, "sweep")):
        budget = Budget.from_params(p, b)
        assert (s.budget, s.seeds, s.rounds, s.evaluate_every) == (
            b,
            budget.seeds,
            budget.rounds,
            budget.evaluate_every,
        )
        assert (s.train.epochs, s.train.lr_decay, s.model.image_size) == (
            budget.local_epochs,
            budget.lr_decay,
            budget.size_px,
        )
    assert study.train.optimizer == sweep.train.optimizer and study.distill == sweep.distill
