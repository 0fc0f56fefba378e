"""The validate stage: a bad value of any param any stage reads fails before any stage runs,
with a message naming the key; a data folder that does not exist names its param."""

from pathlib import Path

import pytest
import yaml

from fogl.config import Params
from fogl.errors import ConfigError
from tools.scripts import load_script

ROOT = Path(__file__).resolve().parents[1]
validate = load_script("stages/validate.py")


def _params(tmp_path, **changes) -> Params:
    data = yaml.safe_load((ROOT / "params.yaml").read_text())
    for dotted, value in changes.items():
        node = data
        *parents, last = dotted.split(".")
        for k in parents:
            node = node[k]
        node[last] = value
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    return Params.load(path)


def test_the_repositorys_params_are_valid(tmp_path):
    validate.check_data_folders(validate.read_params(_params(tmp_path)), "params.yaml")


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("r", 1.5, "r"),
        ("algorithm", "foo", "foo"),
        ("sweep_budget.rounds", 0, "sweep_budget.rounds = 0"),
        ("study_budget.rounds", 1, "study_budget.rounds = 1"),
        ("sweep_budget.seeds", [], r"sweep_budget.seeds = \[\]"),
        ("study_budget.seeds", [1, 1], r"study_budget.seeds = \[1, 1\]"),
        ("study_budget.local_epochs", 0, "study_budget.local_epochs"),
        ("sweep_budget.lr_decay", 2.0, "sweep_budget.lr_decay"),
        ("study_budget.evaluate_every", 0, "study_budget.evaluate_every"),
        ("compute.workers", 0, "compute.workers"),
        ("generate.cornell_views_per_object", 0, "generate.cornell_views_per_object"),
        ("sweep_budget.size_px", 30, "sweep_budget.size_px = 30"),
        ("study_budget.size_px", 30, "study_budget.size_px = 30"),
        ("fogl.step1_max_share", 1.0, "fogl.step1_max_share"),
        ("partition.n_robots", 1000, "partition.n_robots = 1000"),
        ("tracking.mlflow", "yes", "tracking.mlflow"),
        ("tracking.uri", 5000, "tracking.uri"),
        ("compute.backend", "slurm", "compute.backend"),
        (
            "compute.ray_address",
            "head",
            r"compute.ray_address = 'head': expected 'auto' or host:port",
        ),
        ("compute.ray_address", "head:0", "compute.ray_address"),
        ("calibration.generate_seed", -1, "calibration.generate_seed"),
        ("calibration.object_folds", 1, "calibration.object_folds"),
        ("calibration.seeds", [], r"calibration.seeds = \[\]"),
        ("calibration.short_rounds", 0, "calibration.short_rounds"),
    ],
)
def test_bad_values_name_their_key(tmp_path, key, value, message):
    with pytest.raises(ConfigError, match=message):
        validate.read_params(_params(tmp_path, **{key: value}))


def test_the_calibration_draw_is_never_the_tables(tmp_path):
    p = _params(tmp_path, **{"generate.seed": 3, "calibration.generate_seed": 3})
    with pytest.raises(ConfigError, match=r"calibration.generate_seed = 3 equals generate.seed"):
        validate.read_params(p)


def test_missing_data_folder_names_its_param(tmp_path):
    data = validate.read_params(_params(tmp_path, **{"data.cornell_dir": "/nonexistent"}))
    with pytest.raises(ConfigError, match=r"data.cornell_dir = '/nonexistent': no such folder"):
        validate.check_data_folders(data, "params.yaml")


@pytest.mark.parametrize("value", ["estimate", None, 12.5])
def test_bandwidth_is_a_number_or_estimate(tmp_path, value):
    from fogl.experiments.settings import Settings

    p = _params(tmp_path, **{"fogl.bandwidth": value})
    bandwidth = Settings.from_params(p, "study").fogl.bandwidth
    assert bandwidth == (None if value in ("estimate", None) else value)


@pytest.mark.parametrize("value", ["auto", 0, -1.0, True])
def test_bad_bandwidth_names_its_key(tmp_path, value):
    with pytest.raises(ConfigError, match="fogl.bandwidth"):
        validate.read_params(_params(tmp_path, **{"fogl.bandwidth": value}))


@pytest.mark.parametrize(
    "uri", ["", "sqlite:///tmp/mlflow.db", "file:///tmp/mlruns", "/tmp/mlruns"]
)
def test_a_remote_ray_head_needs_a_tracking_server(tmp_path, uri):
    p = _params(
        tmp_path,
        **{"compute.backend": "ray", "compute.ray_address": "10.0.0.7:6379", "tracking.uri": uri},
    )
    with pytest.raises(ConfigError, match=r"compute.ray_address = '10.0.0.7:6379'.*tracking.uri"):
        validate.read_params(p)


@pytest.mark.parametrize(
    "address, uri",
    [
        ("10.0.0.7:6379", "http://10.0.0.7:5000"),  # a server every machine reaches
        ("127.0.0.1:6379", ""),  # a cluster on this machine
        ("auto", ""),
    ],
)
def test_ray_with_a_server_or_a_cluster_here_is_valid(tmp_path, monkeypatch, address, uri):
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    changes = {"compute.backend": "ray", "compute.ray_address": address, "tracking.uri": uri}
    validate.read_params(_params(tmp_path, **changes))


def test_an_empty_tracking_uri_means_mlflows_own_setting(tmp_path, monkeypatch):
    # tracking.uri "" defers to MLFLOW_TRACKING_URI, so a server named there is a server
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "http://10.0.0.7:5000")
    changes = {"compute.backend": "ray", "compute.ray_address": "10.0.0.7:6379"}
    validate.read_params(_params(tmp_path, **changes))
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "sqlite:///tmp/mlflow.db")
    with pytest.raises(ConfigError, match="tracking.uri"):
        validate.read_params(_params(tmp_path, **changes))
