"""MLflow logging: the only module that imports mlflow.

Every cell (and every focus run) becomes one MLflow run with its parameters, per-round metrics
(logged in batches), the FOGL Step-1 record and heatmap, and the final models; FOGL runs get
nested runs for Step 1 and each Step-2 cluster. Tags carry the git commit, the DVC stage and the
DVC experiment name (``DVC_EXP_NAME``). ``tracking.uri`` names the store (:func:`use_store`: an
MLflow server for a cluster, docs/cluster.md); the default is ``sqlite:///<repo>/mlflow.db`` with
artifacts in ``<repo>/mlartifacts``, where ``<repo>`` is the repository DVC runs for (also for
``--temp`` and queued experiments, see :func:`repo_root`), so every run logs into the one store.
Only the stage's main process writes to the store.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from .network import free_port

EXPERIMENT = "fogl"


def repo_root() -> Path:
    """The repository the pipeline belongs to. DVC sets ``DVC_ROOT`` to it for every stage,
    also under ``dvc exp run --temp`` and queued experiments, whose stages run in a temporary
    copy (``.dvc/tmp/exps/...``) that is deleted afterwards; outside DVC, the current
    directory."""
    return Path(os.environ.get("DVC_ROOT") or Path.cwd())


_LOCKED: set[Path] = set()  # stores this process holds the lock of (the lock is re-entrant)


@contextlib.contextmanager
def _store_lock(root: Path):
    """Hold ``<root>/mlflow.db.lock`` (an exclusive file lock): processes that open a fresh
    store at once would otherwise run its schema migrations side by side and leave it broken,
    and two that log the same cell at once would both log it."""
    import fcntl

    root = root.resolve()
    if root in _LOCKED:
        yield
        return
    root.mkdir(parents=True, exist_ok=True)
    with open(root / "mlflow.db.lock", "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        _LOCKED.add(root)
        try:
            yield
        finally:
            _LOCKED.discard(root)
            fcntl.flock(f, fcntl.LOCK_UN)


def default_tracking_uri(root: Path | None = None) -> str:
    return f"sqlite:///{((root or repo_root()) / 'mlflow.db').resolve()}"


_STORE: dict = {}  # "uri": the store tracking.uri names, set by use_store


def use_store(uri: str) -> None:
    """Log into ``uri`` (``tracking.uri``) from now on in this process; "" keeps the default
    (``MLFLOW_TRACKING_URI``, else the repository's sqlite store)."""
    _STORE["uri"] = uri


def _quiet() -> None:
    import logging

    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    logging.getLogger("mlflow").setLevel(logging.ERROR)
    logging.getLogger("alembic").setLevel(logging.ERROR)


def init_store(
    uri: str | None = None, root: Path | None = None, experiment: str = EXPERIMENT
) -> str:
    """Create (once) the store and the experiment; returns the experiment id."""
    _quiet()
    import mlflow

    root = root or repo_root()
    uri = (
        uri
        or _STORE.get("uri")
        or os.environ.get("MLFLOW_TRACKING_URI")
        or default_tracking_uri(root)
    )
    with _store_lock(root):
        mlflow.set_tracking_uri(uri)
        exp = mlflow.get_experiment_by_name(experiment)
        if exp is None:
            if uri.startswith(("http://", "https://")):  # a tracking server keeps them itself
                return mlflow.create_experiment(experiment)
            artifacts = (root / "mlartifacts").resolve()
            artifacts.mkdir(parents=True, exist_ok=True)
            return mlflow.create_experiment(experiment, artifact_location=artifacts.as_uri())
        return exp.experiment_id


@contextlib.contextmanager
def _mlflow_run(**kwargs):
    """``mlflow.start_run`` whose run ends as KILLED when the process is interrupted (SIGINT,
    SIGTERM: see fogl.cli) and as FAILED on an error, never left RUNNING."""
    import mlflow

    with mlflow.start_run(**kwargs) as run:
        try:
            yield run
        except KeyboardInterrupt:
            mlflow.end_run("KILLED")
            raise


def git_commit(root: Path | None = None) -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=root or repo_root(),
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


_ENDED_BY = {True: "stopping rule", False: "cap"}


def _tags(stage: str, extra: dict | None = None) -> dict:
    tags = {
        "git_commit": git_commit(),
        "dvc_stage": stage,
        "dvc_exp_name": os.environ.get("DVC_EXP_NAME", ""),
    }
    tags.update(extra or {})
    return tags


def _log_batch(
    client, run_id: str, metrics: list[tuple[str, float, int]], params: dict | None = None
) -> None:
    from mlflow.entities import Metric, Param

    now = int(time.time() * 1000)
    ms = [Metric(k, float(v), now, int(step)) for k, v, step in metrics if v is not None]
    ps = [Param(k, str(v)[:500]) for k, v in (params or {}).items()]
    # the REST limits: 1000 metrics / 100 params per call
    for i in range(0, max(len(ms), 1), 1000):
        client.log_batch(run_id, metrics=ms[i : i + 1000], params=ps if i == 0 else [])


def settings_params(settings) -> dict:
    t = settings.train
    return {
        "budget": settings.budget,
        "rounds": settings.rounds,
        "local_epochs": t.epochs,
        "batch_size": t.batch_size,
        "optimizer": t.optimizer,
        "lr": t.lr,
        "lr_decay": t.lr_decay,
        "image_size": settings.model.image_size,
        "channel_size": settings.model.channel_size,
        "n_robots": settings.partition.n_robots,
        "prox_mu": settings.prox_mu,
        "beta": settings.fogl.beta,
        "gamma": settings.fogl.gamma,
        "step1_max_rounds": settings.fogl.step1_max_rounds,
        "bandwidth": settings.fogl.bandwidth,
        "bandwidth_noise_floor": settings.fogl.bandwidth_noise_floor,
        "views": settings.fogl.views,
        "aux_margin": settings.fogl.aux_margin,
    }


def _holding_store_lock(fn):
    """Run ``fn`` under the store's lock (several processes log into one store: queued
    experiments run side by side)."""

    @functools.wraps(fn)
    def locked(*args, **kwargs):
        with _store_lock(repo_root()):
            return fn(*args, **kwargs)

    return locked


@_holding_store_lock
def log_cell(
    result,
    settings,
    stage: str,
    model_files: list[Path] = (),
    ensemble_model=None,
    extra_tags: dict | None = None,
) -> str:
    """Log one finished cell (a :class:`fogl.experiments.CellResult`); returns the run id.

    With a ``cell_digest`` in ``extra_tags`` (the cell cache's key: spec, settings, data, code)
    a cell is logged once: a finished run with the same digest is kept and nothing is logged;
    earlier attempts that ended unfinished (KILLED, FAILED) are deleted first."""
    _quiet()
    import mlflow
    from mlflow.tracking import MlflowClient

    from .reporting.figures import cross_evaluation_heatmap

    exp_id = init_store()  # first: it sets the tracking URI the client resolves
    client = MlflowClient()
    spec = result.spec
    tags = _tags(stage, {"cell": spec.label, "seed": str(spec.seed), **(extra_tags or {})})
    if "cell_digest" in tags:
        finished = _replace_attempts(client, exp_id, tags["cell_digest"])
        if finished is not None:
            return finished
    with _mlflow_run(experiment_id=exp_id, run_name=spec.run_label, tags=tags) as run:
        rid = run.info.run_id
        params = {
            f"cell.{k}": v
            for k, v in result.summary().items()
            if k in ("method", "variant", "r", "scenario", "backbone", "init", "seed", "replica")
        }
        params.update(settings_params(settings))
        metrics = []
        # robots that did not answer (a deployment's dead or slow machines); never in simulation
        missing = [len(h.get("extra", {}).get("missing", [])) for h in result.history]
        for h, n_missing in zip(result.history, missing):
            step = h["round"] + 1
            metrics += [
                ("test_accuracy", h["accuracy"], step),
                ("mean_local_loss", h["mean_loss"], step),
                ("bytes_down", h["bytes_down"], step),
                ("bytes_up", h["bytes_up"], step),
            ]
            if any(missing):
                metrics.append(("missing_robots", n_missing, step))
        summary = result.summary() | {"seconds": round(result.seconds, 1)}
        for key in (
            "accuracy",
            "seconds",
            "bytes_down",
            "bytes_up",
            "step1_rounds",
            "ari_category",
            "ari_home_office",
        ):
            if key in summary:
                metrics.append(
                    (
                        f"final_{key}"
                        if key in ("accuracy",)
                        else f"total_{key}"
                        if key.startswith("bytes")
                        else key,
                        summary[key],
                        0,
                    )
                )
        if result.fogl:
            metrics += [
                ("n_clusters", len(result.fogl["clusters"]), 0),
                ("n_eliminated", len(result.fogl["eliminated"]), 0),
            ]
        _log_batch(client, rid, metrics, params)
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            (tmp / "history.json").write_text(json.dumps(result.history, indent=1))
            client.log_artifact(rid, str(tmp / "history.json"))
            for f in model_files:
                client.log_artifact(rid, str(f), artifact_path="models")
            if ensemble_model is not None:
                import numpy as np

                size = ensemble_model.image_size
                example = np.zeros((1, 4, size, size), dtype=np.float32)  # (B, depth+RGB, S, S)
                mlflow.pytorch.log_model(
                    ensemble_model,
                    name="fogl_model",
                    input_example=example,
                    pip_requirements=["torch"],
                )
            if result.fogl:
                _log_fogl_children(client, exp_id, rid, result, tags, tmp, cross_evaluation_heatmap)
    return rid


def _replace_attempts(client, exp_id: str, digest: str) -> str | None:
    """The id of a finished run of this cell digest, if any; otherwise delete the earlier
    attempts that ended unfinished (and their nested runs) and return None. A RUNNING one is
    left alone: only a process killed outright leaves one behind for good."""
    attempts = client.search_runs([exp_id], filter_string=f"tags.cell_digest = '{digest}'")
    finished = [r for r in attempts if r.info.status == "FINISHED"]
    if finished:
        return finished[0].info.run_id
    for run in (r for r in attempts if r.info.status in ("KILLED", "FAILED")):
        children = client.search_runs(
            [exp_id], filter_string=f"tags.mlflow.parentRunId = '{run.info.run_id}'"
        )
        for child in children:
            client.delete_run(child.info.run_id)
        client.delete_run(run.info.run_id)
    return None


def _log_fogl_children(client, exp_id, parent_id, result, tags, tmp: Path, heatmap) -> None:

    fogl = result.fogl
    names = fogl["dominant_categories"]
    (tmp / "step1.json").write_text(json.dumps(fogl["step1"], indent=1))
    client.log_artifact(parent_id, str(tmp / "step1.json"))
    last = fogl["step1"][-1]
    if last["matrix"] is not None:
        heatmap(
            last["matrix"],
            last["labels"],
            names,
            tmp / "cross_evaluation.png",
            title=f"{result.spec.label}: M at Step-1 round {last['round'] + 1}",
        )
        client.log_artifact(parent_id, str(tmp / "cross_evaluation.png"))
    child_tags = dict(tags)  # nested=True adds the parent link
    with _mlflow_run(experiment_id=exp_id, run_name="step1", nested=True, tags=child_tags) as step1:
        metrics = []
        for r, h in zip(fogl["step1"], result.history):
            step = r["round"] + 1
            metrics += [
                ("test_accuracy", h["accuracy"], step),
                ("n_clusters", len({k for k in r["labels"] if k >= 0}), step),
                ("n_eliminated", len(r["eliminated"]), step),
                ("bandwidth", r["bandwidth"], step),
            ]
        params = {"rounds": fogl["step1_rounds"], "ended_by": _ENDED_BY[fogl["step1_by_rule"]]}
        _log_batch(client, step1.info.run_id, metrics, params)
        # every round's M is in step1.json; one picture (the last round's) is enough
        client.log_artifact(step1.info.run_id, str(tmp / "step1.json"))
        if (tmp / "cross_evaluation.png").exists():
            client.log_artifact(step1.info.run_id, str(tmp / "cross_evaluation.png"))
    for c, members in enumerate(fogl["clusters"]):
        with _mlflow_run(
            experiment_id=exp_id, run_name=f"step2-cluster{c}", nested=True, tags=child_tags
        ) as child:
            params = {
                "members": members,
                "categories": [names[m] for m in members],
                "weight": fogl["cluster_weights"][c],
            }
            acc = fogl.get("cluster_accuracy", [None] * len(fogl["clusters"]))[c]
            _log_batch(client, child.info.run_id, [("cluster_model_test_accuracy", acc, 0)], params)


# ----------------------------------------------------------------------------- reading a store back


@contextlib.contextmanager
def served_store(
    store: Path, cwd: Path | None = None, env: dict | None = None, wait_s: float = 120.0
):
    """``mlflow server`` over the sqlite ``store`` on a free 127.0.0.1 port; yields its base URL
    once ``/health`` answers, and stops the server on exit."""
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    cmd = [
        sys.executable,
        "-m",
        "mlflow",
        "server",
        "--backend-store-uri",
        f"sqlite:///{Path(store).resolve()}",
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--workers",
        "1",
    ]
    server = subprocess.Popen(
        cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        t0 = time.time()
        while True:
            try:
                urllib.request.urlopen(f"{base}/health", timeout=2)
                break
            except OSError:
                if time.time() - t0 > wait_s:
                    raise RuntimeError(
                        f"mlflow server over {store} did not answer at {base} within {wait_s:.0f} s"
                    ) from None
                time.sleep(1)
        yield base
    finally:
        server.terminate()
        server.wait(timeout=30)


def rest(base: str, path: str, body: dict | None = None) -> dict:
    """One call of MLflow's REST API (``/api/2.0/mlflow/<path>``): POST ``body``, or GET without
    one."""
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(
        f"{base}/api/2.0/mlflow/{path}",
        data=data,
        headers={"Content-Type": "application/json"},
        method="POST" if body is not None else "GET",
    )
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())
