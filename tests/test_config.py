import pytest

from fogl.config import Params, PartitionConfig, PrepareConfig, non_iid_ratio, run_seeds
from fogl.errors import ConfigError

BASE = {
    "seeds": [0, 1, 2],
    "r": 0.5,
    "partition": {"n_robots": 20, "test_fraction": 0.2, "val_fraction": 0.1},
    "prepare": {"size_px": 32, "cornell_crop_px": 240, "jacquard_crop_px": 512},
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
    cfg = PartitionConfig.from_params(Params(BASE))
    assert cfg.n_robots == 20 and len(cfg.robot_categories) == 20


@pytest.mark.parametrize(
    "path, value, message",
    [
        (("r",), 1.5, r"r = 1.5 must be <= 1.0"),
        (("r",), -0.1, r"r = -0.1 must be >= 0.0"),
        (("r",), "high", r"r = 'high' must be of type float"),
        (("partition", "n_robots"), 0, r"partition.n_robots = 0 must be >= 1"),
        (("partition", "n_robots"), True, r"partition.n_robots = True must be of type int"),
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
        PartitionConfig.from_params(p), non_iid_ratio(p)


@pytest.mark.parametrize(
    "seeds, message",
    [
        ([], r"seeds = \[\] must name at least one seed"),
        ([0, 0], r"seeds = \[0, 0\] must be distinct integers >= 0"),
        ([-1], r"seeds = \[-1\] must be distinct"),
        ([0, "1"], r"seeds\[1\] = '1' must be of type int"),
        (3, r"seeds = 3 must be of type list"),
    ],
)
def test_bad_seeds_name_the_key(seeds, message):
    with pytest.raises(ConfigError, match=message):
        run_seeds(Params({**BASE, "seeds": seeds}))


def test_partition_deals_with_the_first_seed():
    assert run_seeds(Params(BASE)) == (0, 1, 2)
    assert PartitionConfig.from_params(Params({**BASE, "seeds": [5, 1]})).seed == 5


def test_missing_key_and_section():
    d = {"seeds": [0]}
    with pytest.raises(ConfigError, match="missing section prepare"):
        PrepareConfig.from_params(Params(d))
    with pytest.raises(ConfigError, match="missing key prepare.size_px"):
        PrepareConfig.from_params(Params({"prepare": {}}))


def test_load_errors(tmp_path):
    with pytest.raises(ConfigError, match="parameter file not found"):
        Params.load(tmp_path / "params.yaml")
    (tmp_path / "params.yaml").write_text("a: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        Params.load(tmp_path / "params.yaml")


def test_repository_params_are_valid():
    from pathlib import Path

    from fogl.config import DataConfig, GenerateConfig

    p = Params.load(Path(__file__).resolve().parents[1] / "params.yaml")
    from fogl.experiments.settings import Settings

    for cfg in (DataConfig, GenerateConfig, PrepareConfig, PartitionConfig, Settings):
        cfg.from_params(p)


def test_step1_cap_must_leave_room_for_step2():
    from pathlib import Path

    from fogl.experiments.settings import Settings

    p = Params.load(Path(__file__).resolve().parents[1] / "params.yaml")
    p.data["fogl"]["step1_max_rounds"] = p.data["train"]["rounds"]
    with pytest.raises(
        ConfigError, match="fogl.step1_max_rounds = .* leaves no round for FOGL's Step 2"
    ):
        Settings.from_params(p)
    p.data["fogl"]["step1_max_rounds"] = 1
    p.data["regressors"]["step1_max_rounds"] = p.data["regressors"]["rounds"]
    with pytest.raises(ConfigError, match="regressors.step1_max_rounds = .* leaves no round"):
        Settings.from_params(p)


def test_training_precision_is_checked_and_reaches_both_budgets():
    from pathlib import Path

    from fogl.experiments.settings import Settings

    p = Params.load(Path(__file__).resolve().parents[1] / "params.yaml")
    p.data["train"]["precision"] = "float16"
    with pytest.raises(
        ConfigError, match=r"train.precision = 'float16' must be one of \['float32', 'bfloat16'\]"
    ):
        Settings.from_params(p)
    p.data["train"]["precision"] = "bfloat16"
    s = Settings.from_params(p)
    assert s.train.precision == s.regressor_train.precision == "bfloat16"
    del p.data["train"]["precision"]  # params.yaml holds every default: a missing key is named
    with pytest.raises(ConfigError, match="missing key train.precision"):
        Settings.from_params(p)
