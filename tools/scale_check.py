"""Oracle and FedAvg (IID and r = 1.0) under a few training settings of about the same compute,
and one of 3.3 times the compute, written to reports/scale_check.md: the evidence behind the
default learning-rate schedule, and on whether a larger budget lifts IID above r = 1.0.

    python tools/scale_check.py

Each setting is a set of params.yaml overrides; every cell is the library's own run_cell (the
same code the table stages run), in compute.workers processes.
"""

from __future__ import annotations

from pathlib import Path

from fogl.compute import pool_workers
from fogl.config import Params
from fogl.experiments import CellSpec
from fogl.experiments.pool import PoolJob, run_cells
from fogl.reporting.measurement import binomial_error, test_set_size

ROOT = Path(__file__).resolve().parents[1]

OUT = ROOT / "reports" / "scale_check.md"
SETTINGS = {
    "lr 0.002, x0.75 per round (6 x 3)": {"train.lr": 0.002, "train.lr_decay": 0.75},
    "lr 0.002, constant (6 x 3)": {"train.lr": 0.002, "train.lr_decay": 1.0},
    "lr 0.005, x0.9 per round (6 x 3)": {"train.lr": 0.005, "train.lr_decay": 0.9},
    "lr 0.01, x0.9 per round (6 x 3)": {"train.lr": 0.01, "train.lr_decay": 0.9},
    "lr 0.005, x0.9 per round (9 x 2)": {
        "train.lr": 0.005,
        "train.lr_decay": 0.9,
        "train.rounds": 9,
        "train.local_epochs": 2,
    },
    "lr 0.002, x0.75 per round, batch 2 (6 x 3)": {
        "train.lr": 0.002,
        "train.lr_decay": 0.75,
        "train.batch_size": 2,
    },
    "lr 0.004, x0.75 per round, batch 8 (6 x 3)": {
        "train.lr": 0.004,
        "train.lr_decay": 0.75,
        "train.batch_size": 8,
    },
    "lr 0.001, x0.75 per round (6 x 3)": {"train.lr": 0.001, "train.lr_decay": 0.75},
    # fewer, longer rounds (local models drift further); the Step-1 cap only has to fit the budget
    "lr 0.002, x0.56 per round (3 x 6)": {
        "train.lr": 0.002,
        "train.lr_decay": 0.56,
        "train.rounds": 3,
        "train.local_epochs": 6,
        "fogl.step1_max_rounds": 1,
    },
    "lr 0.002, x0.9 per round (20 x 3: 3.3x the compute)": {
        "train.lr": 0.002,
        "train.lr_decay": 0.9,
        "train.rounds": 20,
    },
}
CELLS = (CellSpec("oracle", 0.0), CellSpec("fedavg", 0.0), CellSpec("fedavg", 1.0))


def main() -> None:
    workers = pool_workers(
        Params.load(ROOT / "params.yaml").section("compute").get("workers", object)
    )
    rows = []
    for name, overrides in SETTINGS.items():
        job = PoolJob(
            str(ROOT / "params.yaml"),
            str(ROOT / "data/prepared/cornell"),
            overrides=tuple(overrides.items()),
            heldout_dir=str(ROOT / "data/prepared/cornell-heldout"),  # the tables' test set
        )
        results = run_cells(CELLS, job, workers, desc=name)
        rows.append((name, [r.accuracy for r in results], sum(r.seconds for r in results)))
    n_test = test_set_size(ROOT)
    lines = [
        "# Training settings of equal compute (and one larger budget): Oracle and FedAvg",
        "",
        "Command: `python tools/scale_check.py` (default scale otherwise, including "
        "train.precision). Grasp accuracy on the test set (%); "
        f"{n_test} test images, so one cell's binomial standard error is about "
        f"{binomial_error(n_test):.0f} points.",
        "",
        "| setting (rounds x local epochs) | Oracle | FedAvg IID | FedAvg r=1.0 "
        "| IID minus r=1.0 | compute (s) |",
        "|---|---|---|---|---|---|",
    ]
    for name, (oracle, iid, r1), seconds in rows:
        lines.append(
            f"| {name} | {oracle:.2f} | {iid:.2f} | {r1:.2f} | {iid - r1:+.2f} | {seconds:.0f} |"
        )
    OUT.write_text("\n".join(lines) + "\n")
    print(f"scale_check: {len(rows)} settings; report {OUT}")


if __name__ == "__main__":
    main()
