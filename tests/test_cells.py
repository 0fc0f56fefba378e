"""run_cell on the tiny world: every method family runs, results are deterministic."""

from pathlib import Path

import numpy as np
import pytest
import torch

from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.settings import Settings

from .tiny import tiny_prepared

PARAMS = Path(__file__).resolve().parents[1] / "params.yaml"
TINY = {
    "sweep_budget.size_px": 16,
    "model.channel_size": 4,
    "sweep_budget.rounds": 3,
    "sweep_budget.local_epochs": 1,
    "partition.n_robots": 4,
    "partition.test_fraction": 0.25,
    "partition.val_fraction": 0.2,
    "distill.steps": 1,
    "pretrain.epochs": 1,
    "server.aux_copies": 2,
}


@pytest.fixture(scope="module")
def world():
    prepared = tiny_prepared()
    return Settings.load(PARAMS, TINY, budget="sweep"), Datasets(prepared, prepared)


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
    settings, data = world
    res = run_cell(spec, settings, data)
    assert 0 <= res.accuracy <= 100 and len(res.history) == 3
    assert res.history[-1]["accuracy"] == res.accuracy
    summary = res.summary()
    assert summary["cell"] == spec.label
    if spec.variant != "none":
        assert "ari_category" in summary and res.fogl["step1"]


def test_cells_are_deterministic(world):
    settings, data = world
    a = run_cell(CellSpec("fedavg", 1.0, "fogl"), settings, Datasets(data.cornell))
    b = run_cell(CellSpec("fedavg", 1.0, "fogl"), settings, Datasets(data.cornell))
    assert a.history == b.history and a.fogl["step1"] == b.fogl["step1"]


def test_results_do_not_depend_on_what_the_process_ran_before(world):
    # sweep workers take cells in any order (longest first), and cache the pretrained start
    from fogl.experiments import run

    settings, data = world
    pretrained = CellSpec("fedavg", 0.0, scenario="cornell", init="cornell")
    run._PRETRAINED.clear()
    first = run_cell(pretrained, settings, data)
    run_cell(CellSpec("fednova", 1.0, "fogl"), settings, data)
    again = run_cell(pretrained, settings, data)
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
    from fogl.experiments.pool import PoolJob, run_cells

    with pytest.raises(ConfigError, match="train.batch_size"):
        job = PoolJob(str(PARAMS), "sweep", str(tmp_path), overrides=(("train.batch_size", 1),))
        run_cells([CellSpec("fedavg", 1.0)] * 2, job, workers=2)


def test_a_seed_deals_its_own_partition_and_start(world):
    from fogl.experiments import build_run

    settings, data = world
    a, b = (build_run(CellSpec("fedavg", 0.5, seed=s), settings, data) for s in (0, 1))
    assert a.settings.seed == 0 and b.settings.seed == 1
    assert not np.array_equal(a.env.test.rows, b.env.test.rows)  # another test split
    assert any(not torch.equal(a.start[k], b.start[k]) for k in a.start)  # another start
    same = build_run(CellSpec("fedavg", 0.5, seed=1), settings, data)
    assert np.array_equal(same.env.test.rows, b.env.test.rows)


def test_heldout_views_join_the_test_split(world):
    from fogl.experiments import build_run

    settings, data = world
    heldout = tiny_prepared(per_category=2, seed=7)
    alone = build_run(CellSpec("fedavg", 1.0), settings, data)
    both = build_run(
        CellSpec("fedavg", 1.0), settings, Datasets(data.cornell, data.cornell, heldout)
    )
    assert len(both.env.test) == len(alone.env.test) + len(heldout)
    torch.testing.assert_close(both.env.test.inputs[: len(alone.env.test)], alone.env.test.inputs)
    # the robots' data is the same
    for r, s in zip(alone.env.robots, both.env.robots):
        assert np.array_equal(r.train_data.rows, s.train_data.rows)
