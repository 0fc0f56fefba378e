"""One MLflow run per cell: logging a cell whose digest already has a finished run adds
nothing; earlier attempts that did not finish are replaced."""

import signal

import pytest

from fogl import tracking
from fogl.errors import Terminated
from fogl.experiments import CellResult

from .test_cell_cache import SPECS, _result
from .tiny import tiny_settings


def _runs(client, exp):
    return [(r.info.run_name, r.info.status) for r in client.search_runs([exp])]


def test_a_cell_is_logged_once_and_killed_attempts_are_replaced(tmp_path, monkeypatch):
    from mlflow.tracking import MlflowClient

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")
    exp = tracking.init_store(root=tmp_path)
    client = MlflowClient()
    settings, result = tiny_settings(), _result(SPECS[0])
    tags = {"cell_digest": "d1"}
    # an attempt killed while it was logging
    with pytest.raises(Terminated):
        with tracking._mlflow_run(experiment_id=exp, run_name=result.spec.run_label, tags=tags):
            raise Terminated(signal.SIGTERM)
    assert _runs(client, exp) == [(result.spec.run_label, "KILLED")]
    first = tracking.log_cell(result, settings, "cells@table2", extra_tags=tags)
    assert _runs(client, exp) == [(result.spec.run_label, "FINISHED")]
    again = tracking.log_cell(result, settings, "cells@table2", extra_tags=tags)
    assert again == first and len(_runs(client, exp)) == 1
    # another digest (changed code or params) is another run
    tracking.log_cell(result, settings, "cells@table2", extra_tags={"cell_digest": "d2"})
    assert len(_runs(client, exp)) == 2


def test_a_stage_in_a_temporary_workspace_logs_into_the_repositorys_store(tmp_path):
    # `dvc exp run --temp` / queued experiments: the stage runs in a copy, DVC_ROOT names the
    # repository; a fresh process (no tracking URI set yet), as a stage is
    import os
    import sqlite3
    import subprocess
    import sys
    from pathlib import Path

    root, workspace = tmp_path / "repo", tmp_path / "repo" / ".dvc" / "tmp" / "exps" / "tmp1"
    workspace.mkdir(parents=True)
    code = (
        "from fogl import tracking\n"
        "from tests.test_cell_cache import SPECS, _result\n"
        "from tests.tiny import tiny_settings\n"
        "tracking.log_cell(_result(SPECS[0]), tiny_settings(), 'cells@table2')\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env |= {"DVC_ROOT": str(root), "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    subprocess.run([sys.executable, "-c", code], cwd=workspace, env=env, check=True)
    with sqlite3.connect(root / "mlflow.db") as db:
        assert db.execute("select status from runs").fetchall() == [("FINISHED",)]
    assert not (workspace / "mlflow.db").exists()


def test_robots_that_did_not_answer_are_logged_per_round(tmp_path, monkeypatch):
    from mlflow.tracking import MlflowClient

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")
    tracking.init_store(root=tmp_path)
    rounds = [{"round": t, "accuracy": 50.0, "bytes_down": 1, "bytes_up": 2, "mean_loss": 0.1}
              for t in range(3)]  # fmt: skip
    rounds[1]["extra"] = {"missing": [4, 7]}
    result = CellResult.from_history(SPECS[0], 50.0, rounds, seconds=1.0)
    run_id = tracking.log_cell(result, tiny_settings(), "deploy")
    history = MlflowClient().get_metric_history(run_id, "missing_robots")
    assert sorted((m.step, m.value) for m in history) == [(1, 0.0), (2, 2.0), (3, 0.0)]
    plain = tracking.log_cell(_result(SPECS[1]), tiny_settings(), "cells@table2")
    assert MlflowClient().get_metric_history(plain, "missing_robots") == []
