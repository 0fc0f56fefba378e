"""The table cells on a Ray cluster on loopback (compute.backend: ray): a head and a second node,
each of one CPU, started here; one table stage of the tiny pipeline run on it from an empty cell
cache writes the bytes the local pool wrote; a node killed mid-run costs only its running cells;
an unreachable head fails the stage fast, naming the address; SIGTERM stops the stage and its
cells, and a run closed early cancels its cells; with tracking.uri at an MLflow server every cell
is one FINISHED run there."""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from fogl.compute import Backend
from fogl.data.prepared import PreparedRoot
from fogl.experiments.cluster import RayCluster
from fogl.experiments.loopback_cluster import LoopbackCluster
from fogl.experiments.paper import sweep_groups
from fogl.experiments.pool import PoolJob, longest_first
from fogl.experiments.settings import Settings
from fogl.network import free_port
from fogl.tracking import rest, served_store

from .e2e import copy_built_repo, run, stage_env

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("ray_cluster")]

TABLE = "table2"
CELLS = Path("results/cells") / TABLE
MODELS = Path("results/models") / TABLE


@pytest.fixture(scope="module")
def cluster():
    with LoopbackCluster(nodes=2, cpus=1) as c:
        yield c


def _digest(repo: Path) -> dict[str, str]:
    files = [repo / CELLS / "cells.json", *sorted((repo / MODELS).iterdir())]
    files += sorted((repo / "reports" / "tables").rglob("*"))
    return {
        str(f.relative_to(repo)): hashlib.sha256(f.read_bytes()).hexdigest()
        for f in files
        if f.is_file()
    }


@pytest.fixture(scope="module")
def reference(tiny_pipeline_repo) -> dict[str, str]:
    """What the local pool wrote: the table's cells and models, and the tables."""
    return _digest(tiny_pipeline_repo)


def _on_cluster(repo: Path, address: str, uri: str = "") -> Path:
    """``repo`` set to run its cells on the cluster at ``address``, its cell cache emptied."""
    params = yaml.safe_load((repo / "params.yaml").read_text())
    params["compute"] |= {"backend": "ray", "ray_address": address}
    params["tracking"]["uri"] = uri
    (repo / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    shutil.rmtree(repo / ".fogl-cache", ignore_errors=True)
    return repo


@pytest.fixture
def repo(tiny_pipeline_repo, tmp_path, cluster) -> Path:
    return _on_cluster(copy_built_repo(tiny_pipeline_repo, tmp_path / "repo"), cluster.address)


def _stage(repo: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "stages/cells.py", TABLE],
        cwd=repo,
        env=stage_env(repo),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def test_cells_on_the_cluster_give_the_local_pools_bytes(repo, cluster, reference):
    proc = run(["dvc", "repro", "--single-item", f"cells@{TABLE}", "tables"], repo, timeout=600)
    out = proc.stdout + proc.stderr
    assert f"Running stage 'cells@{TABLE}'" in out  # DVC ran it ...
    assert f"on the Ray cluster at {cluster.address}: 2 nodes" in out  # ... on the cluster ...
    assert "kept from an earlier run" not in out  # ... which computed every cell
    assert _digest(repo) == reference


def test_a_lost_node_costs_only_its_running_cells(repo, cluster, reference):
    node = cluster.add_node()
    stage = _stage(repo)
    deadline = time.monotonic() + 300
    while not cluster.running_cells(node):
        assert stage.poll() is None, stage.stdout.read()
        assert time.monotonic() < deadline, "no cell ever ran on the added node"
        time.sleep(0.05)
    os.kill(cluster.raylet(node), signal.SIGKILL)  # the node is lost with the cells it was running
    out, _ = stage.communicate(timeout=600)
    assert stage.returncode == 0, out
    assert _digest(repo) == reference


def test_an_unreachable_head_fails_the_stage_fast_and_names_it(repo, reference):
    address = f"127.0.0.1:{free_port()}"  # nothing listens there
    _on_cluster(repo, address)
    t0 = time.monotonic()
    stage = _stage(repo)
    out, _ = stage.communicate(timeout=120)
    assert time.monotonic() - t0 < 30
    assert stage.returncode == 2, out
    assert f"compute.ray_address = '{address}'" in out and "no Ray head answers" in out
    assert _digest(repo) == reference  # the earlier outputs are untouched


def test_sigterm_stops_the_stage_and_its_cells(repo, cluster, reference):
    stage = _stage(repo)
    deadline = time.monotonic() + 300
    while not cluster.running_cells():
        assert stage.poll() is None, stage.stdout.read()
        assert time.monotonic() < deadline, "no cell ever started"
        time.sleep(0.05)
    stage.send_signal(signal.SIGTERM)
    out, _ = stage.communicate(timeout=60)
    assert stage.returncode == 128 + signal.SIGTERM, out
    deadline = time.monotonic() + 20
    while cluster.running_cells():
        assert time.monotonic() < deadline, "cells still run after the stage was stopped"
        time.sleep(0.2)
    assert _digest(repo) == reference  # its partial outputs were removed


def test_a_closed_run_cancels_its_cells_while_the_driver_stays(
    tiny_pipeline_repo, cluster, tmp_path
):
    # A stage that exits ends its Ray job, and with it the job's tasks; here the driver (this
    # process) stays connected, so only the run's own cancellation can stop the cells
    import ray

    repo = tiny_pipeline_repo
    settings = Settings.load(repo / "params.yaml", budget="sweep")
    # every table's cells: without the cancellation they would run for half a minute more
    specs = [cell for cells in sweep_groups(settings.seeds).values() for cell in cells]
    prepared = PreparedRoot(repo / PreparedRoot.of_budget("sweep").path)
    job = PoolJob(
        str(repo / "params.yaml"),
        "sweep",
        str(prepared.cornell),
        str(prepared.jacquard),
        models_dir=str(tmp_path),
        max_model_mb=20.0,
        heldout_dir=str(prepared.heldout),
    )
    on = RayCluster.join(Backend("ray", 1, cluster.address), settings, "cpu")
    try:
        finished = on.run(specs, longest_first(specs), job)
        next(finished)  # one cell done, hundreds to go
        finished.close()
        # the running cells are killed and the queued ones never start (within seconds, on a
        # machine busy with other tests; uncancelled, the queue would run on for half a minute)
        deadline = time.monotonic() + 10
        while cluster.running_cells():
            assert time.monotonic() < deadline, "cells still run after the run was closed"
            time.sleep(0.05)
        for _ in range(20):
            assert not cluster.running_cells(), "a cell started after the run was closed"
            time.sleep(0.1)
    finally:
        ray.shutdown()


def test_every_cell_is_one_finished_run_in_the_tracking_server(repo, tmp_path, cluster):
    with served_store(tmp_path / "server.db", cwd=tmp_path) as base:
        _on_cluster(repo, cluster.address, base)
        for _ in range(2):  # the second run takes every cell from the cache: nothing new logged
            out = _stage(repo).communicate(timeout=600)[0]
            assert "cells@table2:" in out, out
        exp = rest(base, "experiments/get-by-name?experiment_name=fogl")["experiment"]
        runs, token = [], None
        while True:
            page = rest(
                base,
                "runs/search",
                {
                    "experiment_ids": [exp["experiment_id"]],
                    "filter": f"tags.dvc_stage = 'cells@{TABLE}'",
                    "max_results": 1000,
                    **({"page_token": token} if token else {}),
                },
            )
            runs += page.get("runs", [])
            if not (token := page.get("next_page_token")):
                break
    tags = [{t["key"]: t["value"] for t in r["data"]["tags"]} for r in runs]
    top = [(r, t) for r, t in zip(runs, tags) if "mlflow.parentRunId" not in t]
    cells = json.loads((repo / CELLS / "cells.json").read_text())["cells"]
    assert len(top) == len(cells)
    assert len({t["cell_digest"] for _, t in top}) == len(cells)
    assert {r["info"]["status"] for r in runs} == {"FINISHED"}
