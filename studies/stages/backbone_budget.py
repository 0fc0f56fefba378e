"""Stage `backbone_budget` (studies/dvc.yaml): Exp 5's AlexNet and ResNet-50 Oracle (Table VI's
Oracle cell at IID) at the default regressors' budget and two others, with the untrained start
model's accuracy, on the calibration draw (fogl.studies.backbone_budget), in a process pool
(compute.workers processes); the cells are kept in the cell cache.

Reads: seeds, partition, prepare.size_px, model, train, regressors, fedprox, distill, server,
fogl, pretrain, compute, calibration.generate_seed
Writes: reports/backbone_budget.md, reports/backbone_budget.json
"""

from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Params, calibration_seed
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.backbone_budget import budgets, report, run_task, study_tasks
from fogl.studies.common import DataDirs, StudyJob, run_tasks

DATA = DataDirs("data/calibration/prepared/cornell", "data/calibration/prepared/cornell-heldout")
MARKDOWN, JSON = Path("reports/backbone_budget.md"), Path("reports/backbone_budget.json")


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
    all_budgets = budgets(base)
    tasks = study_tasks(base.seeds, all_budgets)
    job = StudyJob("params.yaml", DATA)
    results, minutes = run_tasks(run_task, tasks, job, cfg["workers"], "backbone budget")
    text = report(
        results,
        base.seeds,
        all_budgets,
        base,
        minutes,
        machine(),
        MARKDOWN,
        JSON,
        cfg["generate_seed"],
    )
    print(f"backbone_budget: {len(results)} runs in {minutes:.0f} min; {len(text)} chars")


if __name__ == "__main__":
    run(main)
