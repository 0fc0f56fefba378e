"""One MLflow store: stages of temporary and queued DVC experiments log into the repository's
store (DVC_ROOT), and processes that create a fresh store at once leave it whole."""

import multiprocessing as mp
import sqlite3

from fogl import tracking


def test_store_is_the_repositorys_under_temporary_workspaces(tmp_path, monkeypatch):
    temp_copy = tmp_path / ".dvc" / "tmp" / "exps" / "standalone" / "tmp1234"
    temp_copy.mkdir(parents=True)
    monkeypatch.chdir(temp_copy)
    monkeypatch.delenv("DVC_ROOT", raising=False)
    assert tracking.repo_root() == temp_copy  # outside DVC: the current directory
    monkeypatch.setenv("DVC_ROOT", str(tmp_path))  # what DVC sets for every stage it runs
    assert tracking.repo_root() == tmp_path
    assert tracking.default_tracking_uri() == f"sqlite:///{(tmp_path / 'mlflow.db').resolve()}"


def _open_store(root: str) -> str:
    import os

    os.environ.pop("MLFLOW_TRACKING_URI", None)
    from pathlib import Path

    return tracking.init_store(root=Path(root))


def test_processes_creating_a_fresh_store_at_once_leave_it_whole(tmp_path):
    with mp.get_context("spawn").Pool(4) as pool:
        ids = pool.map(_open_store, [str(tmp_path)] * 4)
    assert len(set(ids)) == 1  # one experiment
    with sqlite3.connect(tmp_path / "mlflow.db") as db:
        tables = {r[0] for r in db.execute("select name from sqlite_master where type='table'")}
        (experiments,) = db.execute(
            "select count(*) from experiments where name = ?", (tracking.EXPERIMENT,)
        ).fetchone()
    assert "runs" in tables and not any(t.startswith("_alembic_tmp") for t in tables)
    assert experiments == 1
