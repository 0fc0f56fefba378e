"""The studies beside the calibration (studies/dvc.yaml): the convergence study's stretched
budgets and paired gains, the regressors' budget study on Table VI's Oracle cell, FOGL's
mechanism study, and what they share (settings with overrides, cells kept in the cell cache)."""

import json
import math

import numpy as np
import pytest

from fogl.config import Params
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.settings import Settings
from fogl.method import fogl as fogl_method
from fogl.studies import backbone_budget, convergence, fogl_mechanism
from fogl.studies.common import StudyContext, run_tasks

from .tiny import DEFAULTS, PARAMS, TINY, tiny_prepared

SMALL = {**TINY, "sweep_budget.rounds": 2, "sweep_budget.local_epochs": 1}


def _context(tmp_path=None, judged=False, **overrides) -> StudyContext:
    params = Params.load(PARAMS).with_overrides({**SMALL, **overrides})
    prepared = tiny_prepared()
    if tmp_path is None:
        return StudyContext(params, Datasets(prepared), "sweep", judged=judged)
    data_dir = tmp_path / "data"
    data_dir.mkdir()
    (data_dir / "x").write_text("the bytes the cache key is digested from")
    return StudyContext(
        params,
        Datasets(prepared),
        "sweep",
        data_dirs=(str(data_dir),),
        cache_root=tmp_path / "cache",
    )


# ---------------------------------------------------------------- what the studies share


def test_a_cell_is_run_once_and_then_kept(tmp_path):
    context = _context(tmp_path)
    spec = CellSpec("fedavg", 1.0, seed=0)
    first = context.cell(spec)
    assert first.accuracy == run_cell(spec, context.settings(), context.data).accuracy
    assert len(list((tmp_path / "cache").iterdir())) == 1
    kept = context.cell(spec)  # from the cache: the recorded wall time comes back
    assert kept.accuracy == first.accuracy and kept.seconds == first.seconds
    # other settings are another cell
    context.cell(spec, {"train.lr": 0.02})
    assert len(list((tmp_path / "cache").iterdir())) == 2


def test_tasks_run_in_this_process_for_a_context():
    context = _context()
    tasks = [("FedAvg IID", 2, 0), ("FedAvg r=1.0", 2, 0)]
    results, minutes = run_tasks(convergence.run_task, tasks, context, 2, "test")
    assert set(results) == set(tasks)
    assert all(0.0 <= r["accuracy"] <= 100.0 and r["history"] for r in results.values())


# ---------------------------------------------------------------- convergence


def test_a_longer_budget_stretches_the_same_schedule():
    for rounds in (DEFAULTS.rounds, 2 * DEFAULTS.rounds, 4 * DEFAULTS.rounds):
        o = convergence.budget_overrides(DEFAULTS, rounds)
        assert o["sweep_budget.rounds"] == rounds
        s = Settings.from_params(Params.load(PARAMS).with_overrides(o), "sweep")
        assert s.fogl.step1_max_rounds < rounds  # the cap follows its rule
        # the whole schedule decays as much as the default one
        assert o["sweep_budget.lr_decay"] ** rounds == pytest.approx(
            DEFAULTS.train.lr_decay**DEFAULTS.rounds, rel=1e-12
        )
    # the default budget is the default settings exactly (so its cells are the calibration's)
    o = convergence.budget_overrides(DEFAULTS, DEFAULTS.rounds)
    assert o["sweep_budget.lr_decay"] == DEFAULTS.train.lr_decay
    s = Settings.from_params(Params.load(PARAMS).with_overrides(o), "sweep")
    assert s == DEFAULTS
    assert convergence.budgets(DEFAULTS) == [DEFAULTS.rounds * k for k in (1, 2)]


def _fake(accuracy: float, rounds: int) -> dict:
    history = [{"round": t, "accuracy": accuracy} for t in range(rounds)]
    return {"accuracy": accuracy, "history": history, "seconds": 1.0}


def test_convergence_gains_and_gaps_are_paired_by_seed(tmp_path):
    seeds, rounds = (0, 1, 2), [6, 12]
    base = {"FedAvg IID": 70.0, "FedAvg r=1.0": 40.0}
    results = {}
    for name, acc in base.items():
        for r in rounds:
            for s in seeds:
                # each seed its own offset: paired differences cancel it
                results[(name, r, s)] = _fake(acc + 10.0 * s + (r // 6), r)
    tasks = convergence.study_tasks(seeds, rounds)
    assert set(tasks) == set(results) and tasks[0][1] == 12  # the longest first
    summary = convergence.summarize(results, seeds, rounds)
    gain = summary["cells"]["FedAvg IID"]["gain_over_default"]
    assert gain["12"]["mean"] == pytest.approx(1.0)
    assert gain["12"]["half_width"] == pytest.approx(0.0, abs=1e-9)  # paired: no spread
    gaps = summary["gaps"]["FedAvg IID minus FedAvg r=1.0"]
    assert gaps["6"]["mean"] == pytest.approx(30.0)
    md, js, fig = tmp_path / "c.md", tmp_path / "c.json", tmp_path / "figures" / "c.png"
    text = convergence.report(results, seeds, rounds, DEFAULTS, 1.0, "m", md, js, fig, 5)
    assert "`dvc repro studies/dvc.yaml:convergence`" in text and "generator seed 5" in text
    assert "R = 12 minus R = 6" in text
    assert fig.is_file() and json.loads(js.read_text())["budgets"] == rounds


# ---------------------------------------------------------------- the regressors' budget


def test_the_backbone_study_runs_table_vis_oracle_cell():
    from fogl.experiments.paper import TABLES, cell_for

    table6 = next(t for t in TABLES if t.number == 6)
    for b in backbone_budget.BACKBONES:
        spec = backbone_budget.oracle_cell(b)
        assert spec == CellSpec("oracle", 0.0, backbone=b)  # no server data needed
        column = next(c for c in table6.columns if c.name == f"{b}/IID")
        assert spec == cell_for(table6, "Oracle", column)


def test_the_regressors_budgets_and_their_overrides():
    rounds, epochs = DEFAULTS.rounds, DEFAULTS.regressor_train.epochs
    budgets = backbone_budget.budgets(DEFAULTS)
    assert (rounds, epochs) in budgets and (rounds, 3 * epochs) in budgets
    assert len(budgets) == len(set(budgets))
    for k in budgets:
        o = backbone_budget.budget_overrides(DEFAULTS, k)
        assert o["sweep_budget.rounds"] == k[0]
        s = Settings.from_params(Params.load(PARAMS).with_overrides(o), "sweep")  # a valid one
        assert (s.rounds, s.regressor_train.epochs) == k
    tasks = backbone_budget.study_tasks((0, 1), budgets)
    assert tasks[0][0] == "resnet50" and tasks[0][1] == max(budgets, key=lambda b: b[0] * b[1])


def test_the_regressors_oracle_target_reads_with_its_interval(tmp_path):
    seeds = (0, 1, 2)
    budgets = [(2, 1), (6, 1), (6, 3)]
    acc = {(2, 1): [20.0, 22.0, 24.0], (6, 1): [40.0, 55.0, 70.0], (6, 3): [70.0, 71.0, 72.0]}
    results = {
        (b, k, s): {
            "accuracy": acc[k][i],
            "start_accuracy": 0.0,
            "trained": acc[k][i] > 0,
            "n_test": 100,
            "seconds": 60.0,
            "history": [],
        }
        for b in backbone_budget.BACKBONES
        for k in budgets
        for i, s in enumerate(seeds)
    }
    rows = backbone_budget.summarize(results, seeds, budgets)
    readings = {(r["backbone"], r["rounds"], r["local_epochs"]): r["reading"] for r in rows}
    assert readings[("alexnet", 2, 1)] == "not met"
    assert readings[("alexnet", 6, 1)] == "met by the mean only"
    assert readings[("resnet50", 6, 3)] == "met"
    md, js = tmp_path / "b.md", tmp_path / "b.json"
    text = backbone_budget.report(results, seeds, budgets, DEFAULTS, 1.0, "m", md, js, 5)
    assert "`dvc repro studies/dvc.yaml:backbone_budget`" in text
    assert f"resnet50 | {DEFAULTS.rounds} x" in text and "(default)" in text


# ---------------------------------------------------------------- FOGL's mechanism


def test_the_mechanism_runs_every_column_at_the_default_views():
    seeds = (0, 1)
    tasks = fogl_mechanism.study_tasks(seeds, 4)
    at_default = {(r, s) for (_, r, k, s) in tasks if k == 4}
    assert at_default == {(r, s) for r in (0.0, 0.25, 0.5, 0.75, 1.0) for s in seeds}
    others = {(r, k) for (_, r, k, _) in tasks if k != 4}
    assert others == {(r, k) for r in (0.0, 1.0) for k in (1, 2, 8)}
    assert len(tasks) == len(set(tasks))
    # a default outside the compared views is run at every column too, the rest as before
    assert {k for (*_, k, _) in fogl_mechanism.study_tasks(seeds, 3)} == {1, 2, 3, 4, 8}
    # with more seeds the other views run over the first three only
    five = fogl_mechanism.study_tasks((0, 1, 2, 3, 4), 4)
    assert {s for (_, _, k, s) in five if k == 4} == {0, 1, 2, 3, 4}
    assert {s for (_, _, k, s) in five if k != 4} == {0, 1, 2}


def test_a_judged_run_reports_clusters_ari_and_eliminations():
    context = _context(judged=True)
    out = fogl_mechanism.run_task(context, ("fedavg", 1.0, 2, 0))
    assert out["step1_rounds"] == 1 and out["clusters"] == len(out["cluster_sizes"]) >= 1
    assert out["eliminated"] == len(out["eliminated_robots"])
    # each of the 4 robots in a cluster or eliminated (all in one if every one was eliminated)
    assert sum(out["cluster_sizes"]) + out["eliminated"] == 4 or out["cluster_sizes"] == [4]
    assert all(math.isfinite(g) for g in out["replacement_gain"])
    assert {"ari_category", "ari_home_office"} <= set(out)


def test_every_elimination_is_judged_on_the_test_set(monkeypatch):
    # robot 0's model replaced by robot 1's in every Step-1 round
    monkeypatch.setattr(fogl_method, "eliminate", lambda m, beta: {0: 1})
    out = fogl_mechanism.run_task(_context(judged=True), ("fedavg", 0.0, 1, 0))
    assert out["eliminated_per_round"] == [1] * out["step1_rounds"]
    assert len(out["replacement_gain"]) == out["step1_rounds"]
    assert all(-100.0 <= g <= 100.0 for g in out["replacement_gain"])


def test_judging_changes_no_result_and_a_mechanism_needs_judged_cells(monkeypatch):
    spec = CellSpec("fedavg", 1.0, variant="fogl", seed=0)
    plain, judged = _context(), _context(judged=True)
    a, b = plain.cell(spec), judged.cell(spec)
    assert a.accuracy == b.accuracy and a.history == b.history
    assert all(not s["replacement_gain"] for s in a.fogl["step1"])
    with pytest.raises(ValueError, match="judged"):
        fogl_mechanism.run_task(plain, ("fedavg", 1.0, 4, 0))
    # the replacement gain: the replacement's test accuracy minus the eliminated robot's
    from fogl.experiments import build_run
    from fogl.federated.evaluation import accuracy
    from fogl.federated.messages import LocalUpdate

    run = build_run(spec, judged.settings(), judged.data)
    hook = fogl_method.CrossEvaluation(run.fogl_config, run.env)
    # two different models: the start model and one local round of robot 0 from it
    trained = run.env.robots[0].train(run.env.model, run.start, 0).state
    states = [run.start, trained, run.start]
    updates = [LocalUpdate(r.id, st, 1, 1, 1.0, 0.0) for r, st in zip(run.env.robots, states)]
    acc = [accuracy(run.env.model, st, run.env.test) for st in states]
    gains = hook.replacement_gains(updates, {0: 1, 2: -1, 1: 0})
    assert gains == pytest.approx([acc[1] - acc[0], acc[0] - acc[1]], abs=1e-3)


def _mechanism_run(clusters: int, eliminated: int) -> dict:
    return {
        "step1_rounds": 4,
        "by_rule": True,
        "eliminated_per_round": [eliminated, eliminated],
        "bandwidth": [20.0],
        "eliminated": eliminated,
        "eliminated_robots": list(range(eliminated)),
        "clusters": clusters,
        "cluster_sizes": [1] * clusters,
        "ari_category": 0.0,
        "ari_home_office": 0.5,
        "replacement_gain": [2.0, -1.0],
        "seconds": 1.0,
    }


def test_the_mechanism_report_has_every_column(tmp_path):
    seeds = (0, 1, 2)
    tasks = fogl_mechanism.study_tasks(seeds, DEFAULTS.fogl.views)
    results = {t: _mechanism_run(2 + t[3], 5) for t in tasks}
    md, js = tmp_path / "m.md", tmp_path / "m.json"
    text = fogl_mechanism.report(results, seeds, DEFAULTS, 1.0, "m", md, js)
    for col in ("IID", "r=0.25", "r=0.5", "r=0.75", "r=1.0"):
        assert f"| fogl-fedavg {col} | 3.00 ± " in text  # clusters 2, 3, 4 over the seeds
    assert "| 2 3 4 | 5 5 5 |" in text  # per seed: clusters, eliminated
    record = json.loads(js.read_text())
    assert record["columns"]["fedavg|r=1.0"]["eliminated"]["mean"] == 5
    assert np.isclose(record["columns"]["fedavg|IID"]["ari_home_office"]["mean"], 0.5)
    assert "## The bandwidth's noise floor on synthetic rows" in text


def test_judged_images_are_a_fixed_seeded_subset_of_the_test_set():
    import torch

    from fogl.federated.data import GraspData

    n = fogl_method.JUDGE_IMAGES + 100
    test = GraspData(torch.zeros(n, 4, 2, 2), np.zeros((n, 1, 4, 2)), np.arange(n))
    a, b = fogl_method.judged_images(test, 0), fogl_method.judged_images(test, 0)
    assert len(a) == fogl_method.JUDGE_IMAGES and list(a.rows) == list(b.rows)
    assert len(set(a.rows.tolist())) == len(a) and list(a.rows) == sorted(a.rows)
    assert list(fogl_method.judged_images(test, 1).rows) != list(a.rows)
    small = test.subset(np.arange(10))
    assert fogl_method.judged_images(small, 0) is small
