"""What a training budget buys the baselines: the Oracle and FedAvg (IID and r = 1.0) on the
calibration draw under candidate budgets, with each cell's compute, written to
reports/scale_check.md. It weighs a budget before it is chosen, on the baseline facts the
calibration may use, and never trains on or scores the tables' images.

    python tools/scale_check.py                  # every setting below, seed 0
    python tools/scale_check.py --seeds 0 1 2 --only "24 px, 6 x 3" --only "32 px, 6 x 5" \
        --out reports/scale_check_seeds.md

Each setting is a set of params.yaml overrides; every cell is the library's own run_cell (the
same code the table stages run), in compute.workers processes, one torch thread each, as the
sweep runs them. The calibration draw (``dvc repro studies/dvc.yaml:calibration_prepare``) is
prepared again at a setting's ``prepare.size_px`` where it differs from the committed one. The
whole sweep's compute at a setting is tools/sweep_cost.py's.
"""

from __future__ import annotations

import argparse
import tempfile
from dataclasses import replace
from pathlib import Path

from fogl.compute import pool_workers
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.prepare import prepared_at_size
from fogl.experiments import CellSpec
from fogl.experiments.pool import PoolJob, run_cells
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
RAW = ROOT / "data" / "calibration" / "raw" / "synthetic-cornell"
PREPARED = ROOT / "data" / "calibration" / "prepared"
OUT = ROOT / "reports" / "scale_check.md"

CONSTANT = {"train.lr": 0.002, "train.lr_decay": 1.0}  # the paper's non-vanishing rate
DECAY = {"train.lr": 0.002, "train.lr_decay": 0.75}  # x0.75 a round
SETTINGS = {
    "32 px, 6 x 3, lr x0.75 a round": DECAY,
    "32 px, 6 x 5": {**CONSTANT, "train.local_epochs": 5},
    "32 px, 20 x 5": {**CONSTANT, "train.rounds": 20, "train.local_epochs": 5},
    "32 px, 4 channels, 6 x 3, lr x0.75 a round": {**DECAY, "model.channel_size": 4},
    "24 px, 6 x 3, lr x0.75 a round": {**DECAY, "prepare.size_px": 24},
    "24 px, 4 channels, 6 x 3, lr x0.75 a round": {
        **DECAY,
        "prepare.size_px": 24,
        "model.channel_size": 4,
    },
    "24 px, 4 channels, 6 x 5": {
        **CONSTANT,
        "prepare.size_px": 24,
        "model.channel_size": 4,
        "train.local_epochs": 5,
    },
    "24 px, 6 x 2": {**CONSTANT, "prepare.size_px": 24, "train.local_epochs": 2},
    "24 px, 6 x 1": {**CONSTANT, "prepare.size_px": 24, "train.local_epochs": 1},
    "16 px, 6 x 3": {**CONSTANT, "prepare.size_px": 16, "train.local_epochs": 3},
    "16 px, 6 x 2": {**CONSTANT, "prepare.size_px": 16, "train.local_epochs": 2},
    "16 px, 6 x 2, batch 2": {
        **CONSTANT,
        "prepare.size_px": 16,
        "train.local_epochs": 2,
        "train.batch_size": 2,
    },
}
CELLS = (CellSpec("oracle", 0.0), CellSpec("fedavg", 0.0), CellSpec("fedavg", 1.0))


def prepared_at(size: int, tmp: Path, params: Params) -> Path:
    """The calibration draw prepared at ``size`` px (the committed folder where it matches)."""
    p = params.with_overrides({"prepare.size_px": size})
    data = replace(DataConfig.from_params(p), cornell_dir=RAW)  # its heldout/ beside it
    return prepared_at_size(PREPARED, data, PrepareConfig.from_params(p), tmp / f"{size}px")


def _text(values: list[float], sign: str = "") -> str:
    """One seed's value, or the mean over seeds ± its 95% interval (one decimal)."""
    iv = mean_ci(values)
    return f"{iv.mean:{sign}.1f}" + ("" if iv.n < 2 else f" ± {iv.half_width:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument(
        "--only",
        action="append",
        help="run only the settings whose name contains this (repeatable)",
    )
    ap.add_argument("--out", default=str(OUT), help="the report (Markdown)")
    args = ap.parse_args()
    params = Params.load(ROOT / "params.yaml")
    workers = pool_workers(params.section("compute").get("workers", object))
    settings = {
        k: v for k, v in SETTINGS.items() if not args.only or any(o in k for o in args.only)
    }
    specs = [replace(c, seed=s) for s in args.seeds for c in CELLS]
    rows = []
    with tempfile.TemporaryDirectory(prefix="scale-check-") as tmp:
        for name, overrides in settings.items():
            size = overrides.get("prepare.size_px", PrepareConfig.from_params(params).size_px)
            root = prepared_at(size, Path(tmp), params)
            job = PoolJob(
                str(ROOT / "params.yaml"),
                str(root / "cornell"),
                overrides=tuple({**overrides, "train.evaluate_every": 1000}.items()),
                heldout_dir=str(root / "cornell-heldout"),
            )
            results = run_cells(specs, job, workers, desc=name)
            rows.append((name, results))
            print(
                f"scale_check: {name}: "
                + ", ".join(
                    f"{r.spec.label.split('|')[0]} {r.spec.r} {r.accuracy:.1f}" for r in results
                ),
                flush=True,
            )
    n_seeds = len(args.seeds)
    lines = [
        "# What a training budget buys the baselines (calibration draw)",
        "",
        f"Command: `python tools/scale_check.py --seeds {' '.join(map(str, args.seeds))}"
        + "".join(f' --only "{o}"' for o in args.only or ())
        + (f" --out {args.out}" if Path(args.out) != OUT else "")
        + "` "
        f"({machine()}). Grasp accuracy (%) on the calibration draw's test split and held-out "
        f"views (generator seed {params.section('calibration').get('generate_seed', int)}, "
        "never the tables' images), "
        + (
            f"the mean over seeds {args.seeds}; "
            if n_seeds > 1
            else f"seed {args.seeds[0]} alone (exploratory: no interval); "
        )
        + "rounds x local epochs, Adam at 0.002 (constant unless said), batch 4 unless said, "
        "GR-ConvNet at 8 channels unless said, the test set scored at the last round only. "
        "*FedAvg cell*: the mean compute of one FedAvg cell (s, one torch thread, two cells "
        "side by side), the cheapest cell of the sweep (tools/sweep_cost.py gives a whole "
        "seed's).",
        "",
        "| setting | Oracle | FedAvg IID | FedAvg r = 1.0 | IID minus r = 1.0 | FedAvg cell (s) |",
        "|---|---|---|---|---|---|",
    ]
    for name, results in rows:
        acc = {}
        for r in results:  # in seed order
            acc.setdefault((r.spec.method, r.spec.r), []).append(r.accuracy)
        o, iid, r1 = acc[("oracle", 0.0)], acc[("fedavg", 0.0)], acc[("fedavg", 1.0)]
        gap = [a - b for a, b in zip(iid, r1)]
        fedavg_s = [r.seconds for r in results if r.spec.method == "fedavg"]
        cells = " | ".join([_text(o), _text(iid), _text(r1), _text(gap, "+")])
        lines.append(f"| {name} | {cells} | {sum(fedavg_s) / len(fedavg_s):.0f} |")
    out = Path(args.out)
    out.write_text("\n".join(lines) + "\n")
    print(f"scale_check: {len(rows)} settings; report {out}")


if __name__ == "__main__":
    main()
