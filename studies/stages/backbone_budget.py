"""Stage `backbone_budget` (studies/dvc.yaml): Exp 5's AlexNet and ResNet-50 Oracle (Table VI's
Oracle cell at IID) at Table VI's budget (the sweep budget) and two others, with the untrained
start model's accuracy, on the calibration draw over calibration.seeds
(fogl.studies.backbone_budget), in a process pool (compute.workers processes); the cells are
kept in the cell cache.

Reads: sweep_budget, partition, model, train, regressors, fedprox, distill, server, fogl,
pretrain, compute, calibration.generate_seed, calibration.seeds
Writes: reports/backbone_budget.md, reports/backbone_budget.json
"""

from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import Budget, Params, calibration_seed, seed_list
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.backbone_budget import budgets, report, run_task, study_tasks
from fogl.studies.common import DataDirs, StudyJob, run_tasks

ROOT = PreparedRoot.of_budget("sweep", CALIBRATION_PREPARED)
DATA = DataDirs(str(ROOT.cornell), str(ROOT.heldout))
MARKDOWN, JSON = Path("reports/backbone_budget.md"), Path("reports/backbone_budget.json")


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(
            p, Budget.from_params(p, "sweep", seed_list(p.section("calibration")))
        ),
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
    job = StudyJob("params.yaml", DATA, "sweep", base.seeds)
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
