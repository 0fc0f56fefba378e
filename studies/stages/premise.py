"""Stage `premise` (studies/dvc.yaml): the paper's central question on the tables' benchmark at
the study budget, over its seeds (fogl.studies.premise): FedAvg and FOGL-FedAvg at every r, the
Oracle and the A/A replicas; the pre-registered claims F1-F3 (Holm), the premise and A/A rows,
the mechanism per r and the figure. The cells are the table cells' own, judged, in a process pool
(compute.workers processes, one torch thread each), kept in the cell cache (a stopped study
resumes) and logged to MLflow (tracking.uri) as the tables' are.

Reads: study_budget, partition, model, train, regressors, fedprox, distill, server, fogl,
pretrain, compute, tracking.mlflow, tracking.uri
Writes: reports/premise.md, reports/premise.json, reports/figures/premise.png
"""

import subprocess
import time
from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Params
from fogl.data.prepared import PreparedRoot
from fogl.experiments.cache import CellCache
from fogl.experiments.pool import PoolJob, run_cells
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.premise import report, study_cells

ROOT = PreparedRoot.of_budget("study")
DATA = (str(ROOT.cornell), str(ROOT.heldout))  # the cache key's folders: fogl_mechanism's too
MARKDOWN, JSON = Path("reports/premise.md"), Path("reports/premise.json")
FIGURE = Path("reports/figures/premise.png")
CLAIMS = "fogl/studies/premise.py"  # the pre-registered claims: the commit that added it


def preregistered() -> dict:
    """The commit that added the claims' module and the later commits that changed it (git's
    answer; empty where there is no repository)."""

    def git(*args) -> list[str]:
        out = subprocess.run(["git", "log", "--format=%h", *args], capture_output=True, text=True)
        return out.stdout.split() if out.returncode == 0 else []

    added = git("--diff-filter=A", "--", CLAIMS)
    if not added:
        return {}
    return {"commit": added[-1], "changed_since": git(f"{added[-1]}..HEAD", "--", CLAIMS)}


def read_params(p: Params) -> dict:
    tracking = p.section("tracking")
    return {
        "settings": Settings.from_params(p, "study").judged(),
        "workers": pool_workers(
            p.section("compute").get("workers", object), f"{p.source}: compute.workers"
        ),
        "mlflow": tracking.get("mlflow", bool),
        "uri": tracking.get("uri", str),
    }


def main() -> None:
    cfg = read_params(Params.load())
    settings = cfg["settings"]
    # no model files kept: the cache key is the one fogl_mechanism's judged cells share
    cache = CellCache(settings, DATA, 0.0)

    def on_result(result):
        if cfg["mlflow"]:
            from fogl.tracking import log_cell

            tags = {"cell_digest": cache.key(result.spec), "study": "premise"}
            log_cell(result, settings, "premise", [], extra_tags=tags)

    if cfg["mlflow"]:
        from fogl.tracking import init_store, use_store

        use_store(cfg["uri"])
        init_store()  # once, before the pool: only this process writes to the store
    job = PoolJob("params.yaml", "study", DATA[0], heldout_dir=DATA[1], judged=True)
    t0 = time.perf_counter()
    results = run_cells(
        study_cells(settings.seeds), job, cfg["workers"], on_result, "premise", cache
    )
    minutes = (time.perf_counter() - t0) / 60
    text = report(results, settings, minutes, machine(), MARKDOWN, JSON, FIGURE, preregistered())
    print(text.splitlines()[-1])


if __name__ == "__main__":
    run(main)
