"""run_cell on the tiny world: every method family runs, results are deterministic."""

from pathlib import Path

import pytest

from fogl.cells import CellSpec, run_cell
from fogl.sweep import settings_from

from .tiny import tiny_prepared

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"
TINY = {
    "prepare.size_px": 16,
    "model.channel_size": 4,
    "train.rounds": 3,
    "train.local_epochs": 1,
    "partition.n_robots": 4,
    "partition.test_fraction": 0.25,
    "partition.val_fraction": 0.2,
    "distill.steps": 1,
    "pretrain.epochs": 1,
    "fogl.step1_max_rounds": 2,
    "server.aux_copies": 2,
}


@pytest.fixture(scope="module")
def world():
    return settings_from(PARAMS, TINY), tiny_prepared()


@pytest.mark.parametrize(
    "spec",
    [
        CellSpec("oracle", 0.0),
        CellSpec("ensemble", 1.0),
        CellSpec("fedprox", 0.5),
        CellSpec("fednova", 1.0, "fogl"),
        CellSpec("feddf", 1.0, "fogl-l", scenario="cornell"),
        CellSpec("feddistill", 0.0, scenario="jacquard", init="jacquard"),
        CellSpec("fedavg", 1.0, "fogl", scenario="cornell", init="cornell"),
    ],
    ids=lambda s: s.label,
)
def test_every_kind_of_cell_runs(world, spec):
    settings, prepared = world
    res = run_cell(spec, settings, prepared, prepared)
    assert 0 <= res.accuracy <= 100 and len(res.history) == 3
    assert res.history[-1]["accuracy"] == res.accuracy
    summary = res.summary()
    assert summary["cell"] == spec.label
    if spec.variant != "none":
        assert "ari_category" in summary and res.fogl["step1"]


def test_cells_are_deterministic(world):
    settings, prepared = world
    a = run_cell(CellSpec("fedavg", 1.0, "fogl"), settings, prepared, None)
    b = run_cell(CellSpec("fedavg", 1.0, "fogl"), settings, prepared, None)
    assert a.history == b.history and a.fogl["step1"] == b.fogl["step1"]


def test_results_do_not_depend_on_what_the_process_ran_before(world):
    # sweep workers take cells in any order (longest first), and cache the pretrained start
    from fogl import cells

    settings, prepared = world
    pretrained = CellSpec("fedavg", 0.0, scenario="cornell", init="cornell")
    cells._PRETRAINED.clear()
    first = run_cell(pretrained, settings, prepared, prepared)
    run_cell(CellSpec("fednova", 1.0, "fogl"), settings, prepared, prepared)
    again = run_cell(pretrained, settings, prepared, prepared)
    assert first.history == again.history and first.accuracy == again.accuracy


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(method="feddf", r=1.0), "needs data on the server"),
        (dict(method="fedavg", r=1.0, variant="fogl-l"), "needs data on the server"),
        (dict(method="fedavg", r=1.0, init="cornell"), "needs data on the server"),
        (dict(method="oracle", r=0.0, variant="fogl"), "not on oracle"),
        (dict(method="fedsgd", r=0.0), "unknown method"),
    ],
)
def test_bad_specs(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CellSpec(**kwargs)


def test_bad_overrides_fail_before_the_pool_starts(tmp_path):
    # a pool whose initializer raises would respawn its workers forever instead
    from fogl.errors import ConfigError
    from fogl.sweep import run_cells

    with pytest.raises(ConfigError, match="train.batch_size"):
        run_cells([CellSpec("fedavg", 1.0)] * 2, PARAMS, tmp_path, None, workers=2, overrides={"train.batch_size": 1})
