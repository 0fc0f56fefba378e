"""Stage `calibration` (studies/dvc.yaml): the synthetic benchmark against published facts,
on the calibration draw (fogl.studies.calibration): image-wise, held-out objects and
leave-one-category-out under central training at a fixed number of optimiser steps, the
single-category transfer on unseen objects, and Table II's FedAvg (every r), local Ensemble
(r = 1.0) and A/A cells read against the paper's baselines; the A/A spread and the smallest paired
effect a number of seeds settles. Per seed of `seeds`, in a process pool (compute.workers
processes); the cells are kept in the cell cache.

Reads: seeds, partition, prepare.size_px, model, train, regressors, fedprox, distill, server,
fogl, pretrain, compute, calibration
Writes: reports/calibration.md, reports/calibration.json, reports/figures/calibration_transfer.png
"""

import time
from pathlib import Path

from fogl.cli import run
from fogl.compute import pool_workers
from fogl.config import CalibrationConfig, Params
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine
from fogl.studies.calibration import ReportPaths, StudyJob, run_study, write_report

CORNELL = Path("data/calibration/prepared/cornell")
HELDOUT = Path("data/calibration/prepared/cornell-heldout")
PATHS = ReportPaths(
    Path("reports/calibration.md"),
    Path("reports/calibration.json"),
    Path("reports/figures/calibration_transfer.png"),
)


def read_params(p: Params) -> dict:
    return {
        "settings": Settings.from_params(p),
        "calibration": CalibrationConfig.from_params(p),
        "workers": pool_workers(
            p.section("compute").get("workers", object), f"{p.source}: compute.workers"
        ),
    }


def main() -> None:
    cfg = read_params(Params.load())
    settings, calibration = cfg["settings"], cfg["calibration"]
    job = StudyJob("params.yaml", str(CORNELL), str(HELDOUT), calibration.object_folds)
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
    )
    print(text.splitlines()[-1])


if __name__ == "__main__":
    run(main)
