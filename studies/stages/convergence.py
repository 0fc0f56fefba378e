"""Stage `convergence` (studies/dvc.yaml): what the default round budget loses against 2x and
4x its rounds (the learning-rate schedule stretched), paired by seed, for the Oracle, FedAvg IID
and FedAvg r = 1.0 on the calibration draw (fogl.studies.convergence), in a process pool
(compute.workers processes); the cells are kept in the cell cache.

Reads: seeds, partition, prepare.size_px, model, train, regressors, fedprox, distill, server,
fogl, pretrain, compute, calibration.generate_seed
Writes: reports/convergence.md, reports/convergence.json, reports/figures/convergence.png
"""

from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Params, calibration_seed
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.common import DataDirs, StudyJob, run_tasks
from fogl.studies.convergence import budgets, report, run_task, study_tasks

DATA = DataDirs("data/calibration/prepared/cornell", "data/calibration/prepared/cornell-heldout")
MARKDOWN, JSON = Path("reports/convergence.md"), Path("reports/convergence.json")
FIGURE = Path("reports/figures/convergence.png")


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(p),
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
    job = StudyJob("params.yaml", DATA)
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
