"""Helpers for end-to-end tests: a temporary git + DVC copy of the repository."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

# The tiny pipeline: every stage and every table cell of the sweep, in a few minutes on a laptop.
TINY_BUDGET = {
    "seeds": [0],
    "size_px": 16,
    "rounds": 2,
    "local_epochs": 1,
    "lr_decay": 0.75,
    "evaluate_every": 1,
}
TINY_PIPELINE = {
    # both budgets alike and tiny: one seed for the sweep (the tables over several seeds:
    # tests/test_tables_stage.py); the focus path runs two in tests/test_pipeline_e2e.py; two
    # rounds, the fewest FOGL runs in (Step 1, then Step 2); one step a round (a robot holds a
    # few dozen images, batch 64)
    "study_budget": TINY_BUDGET,
    "sweep_budget": TINY_BUDGET,
    "generate": {
        "jacquard_objects": 3,
        "jacquard_scenes_per_object": 1,
        "heldout_views_per_object": 1,
    },
    # a small test split (the held-out views add one image of each of the 184 instances)
    "partition": {"n_robots": 3, "test_fraction": 0.05},
    # ResNet-50 at a quarter of its width: its 23.5M parameters were most of the sweep's time
    "model": {
        "channel_size": 2,
        "alexnet_hidden": 16,
        "resnet50_input_px": 16,
        "resnet50_width": 16,
    },
    "train": {"batch_size": 64},
    # batch 64: a quarter of the default's steps (ResNet-50's steps are most of the sweep here)
    "regressors": {"local_epochs": 1, "batch_size": 64},
    "distill": {"steps": 1},
    "server": {"aux_copies": 2},
    "fogl": {"aux_eval_images": 8},
    "pretrain": {"epochs": 1},
}
# pytest-xdist groups (`make test` distributes with --dist loadgroup): the fault tests, which
# share one copy of the built tiny pipeline (a module fixture; the session fixture
# ``tiny_pipeline_repo`` builds it once for all workers), and the loopback federation of
# tests/test_deploy.py (a module fixture)
TINY_PIPELINE_GROUP = "tiny_pipeline"
DEPLOY_GROUP = "deploy"


def repo_files() -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return [f for f in out.stdout.splitlines() if (ROOT / f).is_file()]


def make_repo_copy(dest: Path, params_override: dict | None = None) -> Path:
    """Copy the repository's tracked (and not-ignored) files into ``dest``, apply a params
    override (nested dict merged into params.yaml), and make it a git repository."""
    dest.mkdir(parents=True, exist_ok=True)
    for f in repo_files():
        target = dest / f
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, target)
    if params_override:
        params = yaml.safe_load((dest / "params.yaml").read_text())
        _merge(params, params_override)
        (dest / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    env = stage_env()
    for cmd in (
        ["git", "init", "-q"],
        ["git", "add", "-A"],
        [
            "git",
            "-c",
            "user.name=test",
            "-c",
            "user.email=test@example.com",
            "commit",
            "-qm",
            "copy",
        ],
    ):
        subprocess.run(cmd, cwd=dest, check=True, env=env, capture_output=True)
    return dest


def built_tiny_pipeline(dest: Path) -> Path:
    """A copy of the repository with the tiny pipeline's params, after a whole ``dvc repro``
    (stale reports of the checkout removed first, so the run writes every one of them)."""
    repo = make_repo_copy(dest, TINY_PIPELINE)
    shutil.rmtree(repo / "reports" / "tables", ignore_errors=True)
    (repo / "reports" / "metrics.json").unlink(missing_ok=True)
    run(["dvc", "repro"], repo, timeout=1500)
    return repo


def copy_built_repo(src: Path, dest: Path) -> Path:
    """A copy of a repository DVC ran in (workspace, git, DVC cache, MLflow store), which tests
    may change without touching ``src``. The store's artifact locations are absolute paths, so
    they are moved to the copy's own ``mlartifacts``."""
    shutil.copytree(src, dest, symlinks=True)
    store = dest / "mlflow.db"
    if store.exists():
        old, new = ((r / "mlartifacts").resolve().as_uri() for r in (src, dest))
        with sqlite3.connect(store) as db:
            for table, column in (("experiments", "artifact_location"), ("runs", "artifact_uri")):
                db.execute(f"update {table} set {column} = replace({column}, ?, ?)", (old, new))
    return dest


def _merge(base: dict, override: dict) -> None:
    for k, v in override.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            _merge(base[k], v)
        else:
            base[k] = v


def stage_env(repo: Path | None = None) -> dict:
    """Environment in which ``python`` and ``dvc`` are this interpreter's and ``fogl`` is
    imported from the copy ``repo``."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["DVC_NO_ANALYTICS"] = "1"
    env.pop("MLFLOW_TRACKING_URI", None)
    if repo is not None:
        env["PYTHONPATH"] = str(repo)
    return env


def run(
    cmd: list[str], cwd: Path, check: bool = True, timeout: int = 900
) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        cmd, cwd=cwd, env=stage_env(cwd), capture_output=True, text=True, timeout=timeout
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"{' '.join(cmd)} failed ({proc.returncode}):\n"
            f"{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
        )
    return proc


def tree_size_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())
