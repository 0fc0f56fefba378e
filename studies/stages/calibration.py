"""Stage `calibration` (studies/dvc.yaml): the synthetic benchmark against published facts,
on the calibration draw (fogl.studies.calibration): image-wise, held-out objects and
leave-one-category-out under central training at a fixed number of optimiser steps, the
single-category transfer on unseen objects, and Table II's FedAvg (every r), local Ensemble
(r = 1.0) and A/A cells read against the paper's baselines; the A/A spread and the smallest paired
effect a number of seeds settles; every study-budget candidate tried. At the study budget, per
seed of calibration.seeds, in a process pool (compute.workers processes); the cells are kept in
the cell cache.

Reads: study_budget, partition, model, train, regressors, fedprox, distill, server, fogl,
pretrain, compute, calibration
and reports/budget_candidates.json (every budget candidate tried: tools/budget_candidates.py)
Writes: reports/calibration.md, reports/calibration.json, reports/figures/calibration_transfer.png
"""

import json
import subprocess
import time
from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import CalibrationConfig, Params, calibration_budget
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.calibration import ReportPaths, StudyJob, run_study, write_report

ROOT = PreparedRoot.of_budget("study", CALIBRATION_PREPARED)
CANDIDATES = Path("reports/budget_candidates.json")
PATHS = ReportPaths(
    Path("reports/calibration.md"),
    Path("reports/calibration.json"),
    Path("reports/figures/calibration_transfer.png"),
)


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(p, calibration_budget(p)),
        "calibration": CalibrationConfig.from_params(p),
        "workers": pool_workers(
            p.section("compute").get("workers", object), f"{p.source}: compute.workers"
        ),
    }


def main() -> None:
    cfg = read_params(Params.load())
    settings, calibration = cfg["settings"], cfg["calibration"]
    job = StudyJob("params.yaml", str(ROOT.cornell), str(ROOT.heldout))
    t0 = time.perf_counter()
    per_seed, single = run_study(job, settings.seeds, cfg["workers"])
    minutes = (time.perf_counter() - t0) / 60
    text = write_report(
        per_seed,
        PATHS,
        calibration.generate_seed,
        calibration.object_folds,
        settings,
        minutes,
        machine(),
        single,
        calibration.short_rounds,
        candidates(),
    )
    print(text.splitlines()[-1])


def candidates() -> dict:
    """The budget candidates' record, and the commit that fixed the choice (the last one that
    changed the record; git's answer, where there is a repository)."""
    record = json.loads(CANDIDATES.read_text())
    out = subprocess.run(
        ["git", "log", "-1", "--format=%h", "--", str(CANDIDATES)], capture_output=True, text=True
    )
    record["fixed_in"] = out.stdout.strip() if out.returncode == 0 else ""
    return record


if __name__ == "__main__":
    run(main)
