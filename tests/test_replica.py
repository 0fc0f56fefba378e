"""Replicas of a run: the same partition, start model and server, only the robots' training
stream redrawn; replica 0 is the run itself, draw for draw."""

from dataclasses import replace

import numpy as np
import pytest
import torch

from fogl.experiments import CellSpec, Datasets, build_run, run_cell
from fogl.experiments.paper import AA_CELLS, AA_ROW, TABLES, cell_for, sweep_groups
from fogl.federated.robot import _STREAM_ROBOT

from .tiny import tiny_prepared, tiny_settings


@pytest.fixture(scope="module")
def world():
    prepared = tiny_prepared()
    # two rounds of 4 robots, with dropout (its masks are part of the training stream)
    settings = tiny_settings(**{"sweep_budget.rounds": 2, "model.dropout": 0.1})
    return settings, Datasets(prepared)


def state_bytes(states) -> list[bytes]:
    return [v.cpu().numpy().tobytes() for s in states for v in s.values()]


def test_replica_0_is_the_run_itself(world):
    settings, data = world
    zero = CellSpec("fedavg", 0.0, seed=1, replica=0)
    # the labels that key the cell cache, the results and the MLflow runs are as they were
    assert zero.label == "fedavg|IID|server=none|grconvnet|init=scratch"
    assert zero.run_label == zero.label + "|seed=1"
    assert zero.key == "fedavg__IID__server-none__grconvnet__init-scratch__seed-1"
    assert "replica" not in run_cell(zero, settings, data).summary()  # cells.json as it was
    # the robots draw the seed's own stream: the SeedSequence of (seed, stream, robot, round)
    for robot in build_run(zero, settings, data).env.robots:
        old = np.random.default_rng(np.random.SeedSequence([1, _STREAM_ROBOT, robot.id, 3]))
        assert robot.rng(3).integers(2**62, size=4).tolist() == old.integers(2**62, size=4).tolist()


def test_a_replica_redraws_only_the_robots_training_stream(world):
    settings, data = world
    base, rep = CellSpec("fedavg", 1.0), CellSpec("fedavg", 1.0, replica=1)
    assert rep.label == base.label + "|replica=1"
    assert rep.run_label == rep.label + "|seed=0" and rep.key != base.key
    a, b = build_run(base, settings, data), build_run(rep, settings, data)
    assert [r.train_data.rows.tolist() for r in a.env.robots] == [
        r.train_data.rows.tolist() for r in b.env.robots
    ]
    assert [r.validation.rows.tolist() for r in a.env.robots] == [
        r.validation.rows.tolist() for r in b.env.robots
    ]
    assert a.env.test.rows.tolist() == b.env.test.rows.tolist()
    assert state_bytes([a.start]) == state_bytes([b.start])
    for ra, rb in zip(a.env.robots, b.env.robots):
        assert ra.rng(0).integers(2**62) != rb.rng(0).integers(2**62)
    ra, rb = a.execute(), b.execute()
    assert ra.start_accuracy == rb.start_accuracy and ra.bytes_up == rb.bytes_up
    assert any(not torch.equal(x, y) for x, y in zip(ra.states[0].values(), rb.states[0].values()))
    assert rb.summary()["replica"] == 1 and rb.summary()["cell"] == rep.label


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(method="oracle", r=0.0, replica=1), "oracle"),
        (dict(method="fedavg", r=0.0, replica=-1), "replica must be"),
        (dict(method="fedavg", r=0.0, replica=True), "replica must be"),
        (dict(method="fedavg", r=0.0, replica=1.0), "replica must be"),
    ],
)
def test_bad_replicas(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CellSpec(**kwargs)


def test_robot_trained_methods_take_a_replica():
    assert CellSpec("ensemble", 1.0, replica=2).label.endswith("|replica=2")
    assert CellSpec("fednova", 1.0, "fogl", replica=np.int64(1)).replica == 1


def test_the_aa_cells_are_table_2s_fedavg_cells_redrawn():
    t2 = TABLES[0]
    columns = {c.name: c for c in t2.columns}
    assert AA_ROW not in t2.rows and set(AA_CELLS) <= set(columns)
    for name, spec in AA_CELLS.items():
        assert spec.replica == 1 and spec.seed == 0
        assert replace(spec, replica=0) == cell_for(t2, "FedAvg", columns[name])
    table2 = sweep_groups((0, 1, 2))["table2"]
    for spec in AA_CELLS.values():
        assert [c.seed for c in table2 if c.label == spec.label] == [0, 1, 2]
    assert all(
        c.replica == 0 for g, cells in sweep_groups().items() if g != "table2" for c in cells
    )
