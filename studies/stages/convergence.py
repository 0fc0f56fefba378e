"""Stage `convergence` (studies/dvc.yaml): what the study budget loses against twice its rounds
(the learning-rate schedule stretched), paired by seed, for FedAvg IID and FedAvg r = 1.0 on the
calibration draw over calibration.seeds (fogl.studies.convergence), in a process pool
(compute.workers processes); the cells are kept in the cell cache.

Reads: study_budget, partition, model, train, regressors, fedprox, distill, server, fogl,
pretrain, compute, calibration.generate_seed, calibration.seeds
Writes: reports/convergence.md, reports/convergence.json, reports/figures/convergence.png
"""

from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Params, calibration_budget, calibration_seed
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.common import DataDirs, StudyJob, run_tasks
from fogl.studies.convergence import budgets, report, run_task, study_tasks

ROOT = PreparedRoot.of_budget("study", CALIBRATION_PREPARED)
DATA = DataDirs(str(ROOT.cornell), str(ROOT.heldout))
MARKDOWN, JSON = Path("reports/convergence.md"), Path("reports/convergence.json")
FIGURE = Path("reports/figures/convergence.png")


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(p, calibration_budget(p)),
        "generate_seed": calibration_seed(p),
        "workers": pool_workers(
            p.section("compute").get("workers", object), f"{p.source}: compute.workers"
        ),
    }


def main() -> None:
    cfg = read_params(Params.load())
    base = cfg["settings"]
    rounds = budgets(base)
    tasks = study_tasks(base.seeds, rounds)
    job = StudyJob("params.yaml", DATA, "study", base.seeds)
    results, minutes = run_tasks(run_task, tasks, job, cfg["workers"], "convergence")
    text = report(
        results,
        base.seeds,
        rounds,
        base,
        minutes,
        machine(),
        MARKDOWN,
        JSON,
        FIGURE,
        cfg["generate_seed"],
    )
    print(text.splitlines()[-1])


if __name__ == "__main__":
    run(main)
