"""One MLflow run per cell: logging a cell whose digest already has a finished run adds
nothing; earlier attempts that did not finish are replaced."""

import signal

import pytest

from fogl import tracking
from fogl.errors import Terminated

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
        with tracking._mlflow_run(experiment_id=exp, run_name=result.spec.label, tags=tags):
            raise Terminated(signal.SIGTERM)
    assert _runs(client, exp) == [(result.spec.label, "KILLED")]
    first = tracking.log_cell(result, settings, "cells@table2", extra_tags=tags)
    assert _runs(client, exp) == [(result.spec.label, "FINISHED")]
    again = tracking.log_cell(result, settings, "cells@table2", extra_tags=tags)
    assert again == first and len(_runs(client, exp)) == 1
    # another digest (changed code or params) is another run
    tracking.log_cell(result, settings, "cells@table2", extra_tags={"cell_digest": "d2"})
    assert len(_runs(client, exp)) == 2
