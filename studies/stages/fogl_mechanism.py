"""Stage `fogl_mechanism` (studies/dvc.yaml): what FOGL's Step 1 and Step 2 did in Table II's
FOGL-FedAvg cells on the tables' benchmark at the study budget (data/prepared/study/, the prepare
stage's), over its seeds: clusters and
their ARI against the categories and home/office per column, eliminations, Step 1's length, and
the same against the number of validation views at IID and r = 1.0, every elimination judged on
the test set (fogl.studies.fogl_mechanism), in a process pool (compute.workers processes). The
cells are kept in the cell cache; those at the default views are the premise study's (the stage
runs after it: reports/premise.json is a dep for that order alone).

Reads: study_budget, partition, model, train, regressors, fedprox, distill, server, fogl, pretrain,
compute
Writes: reports/fogl_mechanism.md, reports/fogl_mechanism.json
"""

from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Params
from fogl.data.prepared import PreparedRoot
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.common import DataDirs, StudyJob, run_tasks
from fogl.studies.fogl_mechanism import report, run_task, study_tasks

ROOT = PreparedRoot.of_budget("study")
DATA = DataDirs(str(ROOT.cornell), str(ROOT.heldout))
MARKDOWN, JSON = Path("reports/fogl_mechanism.md"), Path("reports/fogl_mechanism.json")
# judged, and cached under the premise study's key: its cells at the default views are read back
JOB = StudyJob("params.yaml", DATA, "study", judged=True)


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(p, "study"),
        "workers": pool_workers(
            p.section("compute").get("workers", object), f"{p.source}: compute.workers"
        ),
    }


def main() -> None:
    cfg = read_params(Params.load())
    settings = cfg["settings"]
    tasks = study_tasks(settings.seeds, settings.fogl.views)
    results, minutes = run_tasks(run_task, tasks, JOB, cfg["workers"], "fogl mechanism")
    report(results, settings.seeds, settings, minutes, machine(), MARKDOWN, JSON)
    print(f"fogl_mechanism: {len(results)} runs in {minutes:.0f} min; report {MARKDOWN}")


if __name__ == "__main__":
    run(main)
