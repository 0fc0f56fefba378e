"""Fault injection on a tiny copy of the pipeline: a table stage killed half-way and rerun redoes
only its unfinished cells and writes the same bytes, leaving no process, temporary or RUNNING
MLflow run behind; a bad param or a corrupt input file fails with a message naming it and
leaves the earlier outputs as they were; two queued experiments run in parallel log into the
repository's one store."""

import hashlib
import os
import signal
import sqlite3
import subprocess
import time
from pathlib import Path

import pytest

from .e2e import TINY_PIPELINE_GROUP, copy_built_repo, run, stage_env

pytestmark = pytest.mark.slow
# the tests on the module's one copy run in one worker, in order
one_copy = pytest.mark.xdist_group(TINY_PIPELINE_GROUP)


def _digest(*paths: Path) -> dict[str, str]:
    out = {}
    for root in paths:
        files = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        out |= {str(f): hashlib.sha256(f.read_bytes()).hexdigest() for f in files}
    return out


def _runs(repo: Path) -> list[tuple]:
    """(stage tag, status) of every active top-level MLflow run in the repository's store."""
    with sqlite3.connect(repo / "mlflow.db") as db:
        return db.execute(
            "select t.value, r.status from runs r join tags t on t.run_uuid = r.run_uuid "
            "where t.key = 'dvc_stage' and r.lifecycle_stage = 'active' and r.run_uuid not in "
            "(select run_uuid from tags where key = 'mlflow.parentRunId')"
        ).fetchall()


def _processes_in(repo: Path) -> list[int]:
    pids = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and os.readlink(proc / "cwd").startswith(str(repo)):
                if (proc / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
                    pids.append(int(proc.name))
        except OSError:
            continue
    return pids


@pytest.fixture(scope="module")
def repo(tiny_pipeline_repo, tmp_path_factory):
    """The tiny pipeline after its `dvc repro` (one seed: the faults are about stopping,
    resuming and bad input, not about the statistics)."""
    return copy_built_repo(tiny_pipeline_repo, tmp_path_factory.mktemp("faults") / "repo")


@one_copy
def test_killed_table_stage_resumes_with_the_same_bytes(repo):
    table = repo / "results" / "cells" / "table2" / "cells.json"
    reference = _digest(table, repo / "results" / "models" / "table2")
    n_cells = len([s for stage, s in _runs(repo) if stage == "cells@table2"])
    subprocess.run(["rm", "-rf", str(repo / ".fogl-cache")], check=True)
    dvc = subprocess.Popen(
        ["dvc", "repro", "--force", "--single-item", "cells@table2"],
        cwd=repo,
        # dvc runs a stage through $SHELL -c; /bin/sh (dash) stays as the stage's parent, the
        # harder case for noticing that dvc was killed
        env=stage_env(repo) | {"SHELL": "/bin/sh"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    kept = repo / ".fogl-cache" / "cells"
    deadline = time.monotonic() + 600
    while len(list(kept.glob("*/record.json"))) < 3:
        assert dvc.poll() is None and time.monotonic() < deadline, "the stage did not get going"
        time.sleep(0.2)
    dvc.send_signal(signal.SIGTERM)  # as `kill <dvc pid>` does
    dvc.wait(timeout=60)
    deadline = time.monotonic() + 30
    while _processes_in(repo) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _processes_in(repo), "the stage or its workers outlived dvc"
    finished = len(list(kept.glob("*/record.json")))
    assert 3 <= finished < n_cells, "the stage ran on after dvc was killed"
    for out in ("cells", "models"):
        assert not list((repo / "results" / out).glob(".table2.tmp-*")), "temporary left"
    assert all(status != "RUNNING" for _, status in _runs(repo))

    # forced: with unchanged deps DVC itself would restore the fixture's outputs from its cache;
    # a rerun after a kill in the first run of new code or params has no such outputs
    out = run(["dvc", "repro", "--force", "--single-item", "cells@table2"], repo).stdout
    assert "Running stage 'cells@table2'" in out
    assert out.count("(kept from an earlier run)") == finished
    assert _digest(table, repo / "results" / "models" / "table2") == reference
    runs = [s for stage, s in _runs(repo) if stage == "cells@table2"]
    assert len(runs) == n_cells and set(runs) == {"FINISHED"}  # no duplicate


def _outputs(repo: Path) -> dict[str, str]:
    outputs = [repo / "data" / d for d in ("prepared", "shards")] + [repo / "results" / "cells"]
    return _digest(*outputs, repo / "reports" / "recategorisation.md")


@one_copy
def test_bad_param_in_an_experiment_fails_and_keeps_the_outputs(repo):
    before, original = _outputs(repo), (repo / "params.yaml").read_text()
    proc = run(["dvc", "exp", "run", "-S", "r=1.5"], repo, check=False)
    # DVC leaves its -S value there (here `git status` did not show it and `git checkout`
    # did not undo it): put the text back
    (repo / "params.yaml").write_text(original)
    assert proc.returncode != 0 and "failed to reproduce 'validate'" in proc.stderr
    assert "r = 1.5 must be <= 1.0" in proc.stderr and "-S` has written" in proc.stderr
    assert _outputs(repo) == before


@one_copy
@pytest.mark.parametrize(
    "key, value, named",
    [
        ("algorithm", "foo", "algorithm = 'foo'"),
        ("sweep_budget.rounds", 0, "sweep_budget.rounds = 0"),
        ("study_budget.seeds", [], "study_budget.seeds = []"),
        ("partition.n_robots", 1000, "partition.n_robots = 1000"),
        ("compute.workers", 0, "compute.workers = 0"),
        ("sweep_budget.size_px", 30, "sweep_budget.size_px = 30"),
        ("data.cornell_dir", "/nonexistent", "data.cornell_dir = '/nonexistent'"),
    ],
)
def test_bad_param_fails_and_keeps_the_outputs(repo, key, value, named):
    import yaml

    before = _outputs(repo)
    original = (repo / "params.yaml").read_text()
    params = yaml.safe_load(original)
    node = params
    *parents, last = key.split(".")
    for k in parents:
        node = node[k]
    node[last] = value
    (repo / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    try:
        proc = run(["dvc", "repro"], repo, check=False)
    finally:
        (repo / "params.yaml").write_text(original)
    assert proc.returncode != 0 and "failed to reproduce 'validate'" in proc.stderr
    assert named in proc.stderr
    assert _outputs(repo) == before


@one_copy
def test_corrupt_input_file_fails_and_keeps_the_outputs(repo, tmp_path):
    corrupt = tmp_path / "cornell"
    subprocess.run(["cp", "-r", str(repo / "data" / "raw" / "synthetic-cornell"), str(corrupt)])
    bad = corrupt / "01" / "pcd0100cpos.txt"
    bad.write_text("120 80\n121 oops\n")
    outputs = [repo / "data" / "prepared", repo / "reports" / "recategorisation.md"]
    before, original = _digest(*outputs), (repo / "params.yaml").read_text()
    proc = run(["dvc", "exp", "run", "-S", f"data.cornell_dir={corrupt}"], repo, check=False)
    (repo / "params.yaml").write_text(original)
    assert proc.returncode != 0
    assert f"{bad}, line 2: expected two numbers" in proc.stderr
    assert _digest(*outputs) == before


def test_queued_experiments_in_parallel_log_into_one_store(tiny_pipeline_repo, tmp_path):
    repo = copy_built_repo(tiny_pipeline_repo, tmp_path / "repo")
    names = ["queued-r025", "queued-r05"]
    for name, r in zip(names, ("0.25", "0.5")):
        # the focus experiment only (the ensemble stage logs it): the cells take no r
        run(["dvc", "exp", "run", "--queue", "-n", name, "-S", f"r={r}", "ensemble"], repo)
    run(["dvc", "queue", "start", "-j", "2"], repo)
    try:
        deadline = time.monotonic() + 900
        while True:
            status = run(["dvc", "queue", "status"], repo).stdout
            if status.count("Success") + status.count("Failed") >= 2:
                break
            assert time.monotonic() < deadline, status
            time.sleep(2)
        assert status.count("Success") == 2, status
    finally:
        run(["dvc", "queue", "stop", "--kill"], repo, check=False)
    with sqlite3.connect(repo / "mlflow.db") as db:
        tables = {r[0] for r in db.execute("select name from sqlite_master where type='table'")}
        logged = {r[0] for r in db.execute("select value from tags where key = 'dvc_exp_name'")}
    assert not any(t.startswith("_alembic_tmp") for t in tables)
    assert set(names) <= logged
