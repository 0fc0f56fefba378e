"""What a training budget buys the baselines: the Oracle and FedAvg (IID and r = 1.0) on the
calibration draw under candidate budgets, with each cell's compute, written to
reports/scale_check.md. It weighs a budget before it is chosen, on the baseline facts the
calibration may use, and never trains on or scores the tables' images.

    python tools/scale_check.py                  # every setting below, seed 0
    python tools/scale_check.py --seeds 0 1 2 --time-fogl --only "32 px, 10 x 8" \
        --out reports/scale_check_study.md

Each setting is a candidate budget (every key of the study budget set, and any shared params
changed), run at the study budget; every cell is the library's own run_cell (the same code the
table stages run), in compute.workers processes, one torch thread each, as the sweep runs them.
``--time-fogl`` also times a FOGL cell a seed, its eliminations judged on the test set as the
premise study's are (the judging is part of its cost), its accuracy never read. The calibration
draw (``dvc repro studies/dvc.yaml:calibration_prepare``) is prepared again at a setting's size
where it differs from the committed one. The report's JSON beside it keeps every value and time;
the whole sweep's compute at a setting is tools/sweep_cost.py's.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

from fogl.compute import pool_workers
from fogl.config import Params, PrepareConfig, calibration_data
from fogl.data.prepare import prepared_at_size
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.pool import PoolJob, study_results
from fogl.experiments.pool import longest_first as pool_order
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "scale_check.md"


NARROW = {"model.channel_size": 4}


def budget(size: int, rounds: int, epochs: int, decay: float = 1.0, **shared) -> dict:
    """A candidate budget as params overrides of the study budget (every key of it set, so a
    setting means the same whatever params.yaml holds), with ``shared`` (dotted keys) on top."""
    keys = {"size_px": size, "rounds": rounds, "local_epochs": epochs, "lr_decay": decay}
    return {f"study_budget.{k}": v for k, v in keys.items()} | shared


# Adam at train.lr (0.002), the learning rate constant unless said (the paper's non-vanishing rate)
SETTINGS = {
    "32 px, 6 x 3, lr x0.75 a round": budget(32, 6, 3, 0.75),
    "32 px, 6 x 5": budget(32, 6, 5),
    "32 px, 20 x 5": budget(32, 20, 5),
    "32 px, 4 channels, 6 x 3, lr x0.75 a round": budget(
        32, 6, 3, 0.75, **{"model.channel_size": 4}
    ),
    "24 px, 6 x 3, lr x0.75 a round": budget(24, 6, 3, 0.75),
    "24 px, 4 channels, 6 x 3, lr x0.75 a round": budget(
        24, 6, 3, 0.75, **{"model.channel_size": 4}
    ),
    "24 px, 4 channels, 6 x 5": budget(24, 6, 5, **NARROW),
    "24 px, 6 x 2": budget(24, 6, 2),
    "24 px, 6 x 1": budget(24, 6, 1),
    "16 px, 6 x 3": budget(16, 6, 3),
    "16 px, 6 x 2": budget(16, 6, 2),
    "16 px, 6 x 2, batch 2": budget(16, 6, 2, **{"train.batch_size": 2}),
    # study-budget candidates: about 80 epochs of local training, split differently
    "32 px, 16 x 5": budget(32, 16, 5),
    "32 px, 20 x 4": budget(32, 20, 4),
    "32 px, 10 x 8": budget(32, 10, 8),
    "32 px, 16 x 5, lr x0.95 a round": budget(32, 16, 5, 0.95),
    "24 px, 24 x 5": budget(24, 24, 5),
    "32 px, 12 x 5": budget(32, 12, 5),
    "32 px, 8 x 10": budget(32, 8, 10),
    "32 px, 8 x 8": budget(32, 8, 8),
    "32 px, 6 x 10": budget(32, 6, 10),
    # sweep-budget candidates: what fits the five tables into the default `dvc repro`'s hour
    "24 px, 6 x 3": budget(24, 6, 3),
    "24 px, 4 x 3": budget(24, 4, 3),
    "32 px, 4 x 3": budget(32, 4, 3),
    "24 px, 6 x 2, lr x0.75 a round": budget(24, 6, 2, 0.75),
    "16 px, 6 x 3, lr x0.75 a round": budget(16, 6, 3, 0.75),
    "24 px, 5 x 2, lr x0.75 a round": budget(24, 5, 2, 0.75),
    "24 px, 4 x 2, lr x0.75 a round": budget(24, 4, 2, 0.75),
    "16 px, 6 x 2, lr x0.75 a round": budget(16, 6, 2, 0.75),
}
CELLS = (CellSpec("oracle", 0.0), CellSpec("fedavg", 0.0), CellSpec("fedavg", 1.0))
# timed only, never scored: what a FOGL cell costs at a setting (its accuracy is dropped unread)
FOGL_TIMED = CellSpec("fedavg", 1.0, variant="fogl")


_W: dict = {}


def _init(job: PoolJob) -> None:
    import torch

    torch.set_num_threads(1)
    _W["settings"], _W["data"] = (
        job.settings(),
        Datasets.load(job.cornell_dir, None, job.heldout_dir),
    )


class _Timed(NamedTuple):
    spec: CellSpec
    seconds: float


def _task(spec: CellSpec) -> tuple:
    """One cell; of a FOGL cell only its time comes back (its accuracy is never read)."""
    res = run_cell(spec, _W["settings"], _W["data"])
    return spec, (res if spec.variant == "none" else _Timed(spec, res.seconds))


def longest_first(specs: list[CellSpec]) -> list[CellSpec]:
    return [specs[i] for i in pool_order(specs)]


def prepared_at(size: int, tmp: Path, params: Params) -> Path:
    """The calibration draw prepared at ``size`` px (the committed folder where it matches)."""
    p = params.with_overrides({"study_budget.size_px": size})
    data = calibration_data(p)
    committed = PreparedRoot.of_budget("study", CALIBRATION_PREPARED).path
    return prepared_at_size(
        committed, data, PrepareConfig.from_params(p, "study"), tmp / f"{size}px"
    )


def picks(only: str, name: str) -> bool:
    """``--only``: the setting of that exact name, or else every setting whose name holds it."""
    return only == name if only in SETTINGS else only in name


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
        help="run only the setting of this name, or else those whose name contains it (repeatable)",
    )
    ap.add_argument("--out", default=str(OUT), help="the report (Markdown; its JSON beside it)")
    ap.add_argument(
        "--time-fogl",
        action="store_true",
        help="also time a FOGL-FedAvg cell at r = 1.0 per seed, its eliminations judged as in the "
        "premise study (its time only: the accuracy is never read)",
    )
    args = ap.parse_args()
    params = Params.load(ROOT / "params.yaml")
    workers = pool_workers(params.section("compute").get("workers", object))
    settings = {
        k: v for k, v in SETTINGS.items() if not args.only or any(picks(o, k) for o in args.only)
    }
    cells = CELLS + ((FOGL_TIMED,) if args.time_fogl else ())
    specs = [replace(c, seed=s) for s in args.seeds for c in cells]
    rows = []
    with tempfile.TemporaryDirectory(prefix="scale-check-") as tmp:
        for name, overrides in settings.items():
            root = prepared_at(overrides["study_budget.size_px"], Path(tmp), params)
            rounds = overrides["study_budget.rounds"]
            job = PoolJob(
                str(ROOT / "params.yaml"),
                "study",
                str(root / "cornell"),
                overrides=tuple({**overrides, "study_budget.evaluate_every": rounds}.items()),
                heldout_dir=str(root / "cornell-heldout"),
                judged=True,  # FOGL timed as the premise study runs it: eliminations judged
            )
            done = study_results(_task, longest_first(specs), workers, _init, (job,), name)
            results = [done[s] for s in specs if s.variant == "none"]
            timed = [done[s].seconds for s in specs if s.variant != "none"]
            rows.append((name, overrides, results, timed))
            print(
                f"scale_check: {name}: "
                + ", ".join(
                    f"{r.spec.label.split('|')[0]} {r.spec.r} {r.accuracy:.1f} ({r.seconds:.0f} s)"
                    for r in results
                )
                + "".join(f", fogl-fedavg timed {t:.0f} s" for t in timed),
                flush=True,
            )
            write(rows, args, params)  # after every setting: a stopped run keeps the finished
    print(f"scale_check: {len(rows)} settings; report {args.out}")


def write(rows: list, args, params: Params) -> Path:
    """The report and its JSON, of the settings finished so far (a stopped run keeps them)."""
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
        "GR-ConvNet at 8 channels unless said, the test set scored at the last round only; "
        "FOGL's Step-1 cap half the rounds. "
        "*FedAvg cell*: the mean compute of one FedAvg cell (s, one torch thread, two cells "
        "side by side), the cheapest cell of the sweep (tools/sweep_cost.py gives a whole "
        "seed's).",
        "",
        "| setting | Oracle | FedAvg IID | FedAvg r = 1.0 | IID minus r = 1.0 | FedAvg cell (s) |",
        "|---|---|---|---|---|---|",
    ]
    record = []
    for name, overrides, results, fogl_s in rows:
        acc, secs = {}, {}
        for r in results:  # in seed order
            acc.setdefault((r.spec.method, r.spec.r), []).append(r.accuracy)
            secs.setdefault(r.spec.method, []).append(r.seconds)
        o, iid, r1 = acc[("oracle", 0.0)], acc[("fedavg", 0.0)], acc[("fedavg", 1.0)]
        gap = [a - b for a, b in zip(iid, r1)]
        fedavg_s = secs["fedavg"]
        cells = " | ".join([_text(o), _text(iid), _text(r1), _text(gap, "+")])
        lines.append(f"| {name} | {cells} | {sum(fedavg_s) / len(fedavg_s):.0f} |")
        record.append(
            {
                "setting": name,
                "overrides": overrides,
                "seeds": args.seeds,
                "oracle": o,
                "fedavg_iid": iid,
                "fedavg_r1": r1,
                "seconds": {
                    "oracle": secs["oracle"],
                    "fedavg": fedavg_s,
                    "fogl_fedavg": fogl_s,
                },
            }
        )
    out = Path(args.out)
    out.write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(
        json.dumps({"machine": machine(), "settings": record}, indent=1) + "\n"
    )
    return out


if __name__ == "__main__":
    main()
