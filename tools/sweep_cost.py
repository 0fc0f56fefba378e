"""What the runs cost at a set of params, estimated from timed cells, written to
reports/sweep_cost.md (+ .json): the default `dvc repro` (the five tables at the sweep budget, the
focus experiment at the study budget and the data stages) and the premise study (at the study
budget).

    python tools/sweep_cost.py                                         # params.yaml as it is
    python tools/sweep_cost.py --set sweep_budget.local_epochs=3 --only-sweep --out /tmp/x

The tables: a cell's kind is everything but its non-IID ratio and seed (method, variant, server
scenario, backbone, initial model, replica): the cells of a kind train the same models on the same
number of images, so they cost about the same. One cell of each kind runs (the one at the largest
r), one per worker process with one torch thread, as the sweep runs them; a seed's estimate is the
sum over the kinds of that time times the kind's count. Exp 4's pretraining, which a sweep worker
computes once per (initial model, seed) and reuses, is timed apart (the same cell twice in one
process) and counted once per worker. The tables' wall time is the seeds' compute over the
workers (the cell stages keep every worker busy).

The study budget: FedAvg at IID and r = 1.0, FOGL-FedAvg at every r of Table II (judged, as the
premise study runs it) and the Oracle are timed; a FedAvg cell at 0 < r < 1 costs the mean of the
two timed, an A/A replica its column's FedAvg cell. The premise study is, per seed of the study
budget, FedAvg and FOGL-FedAvg at every r, the two A/A replicas and the Oracle; the focus
experiment (at its default r) the base algorithm and FOGL, the seeds side by side. The data
stages are an allowance measured on a clean clone.

It reports times only, never an accuracy: a budget can be weighed with it while the benchmark is
calibrated without showing any method's result. It runs on the calibration draw (every kind of
cell, Jacquard server set included; `dvc repro studies/dvc.yaml:calibration_prepare`), so no
method runs on the tables' images while a budget is weighed; where a budget's size is set to
another one, the draw is prepared at it into a temporary folder first.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import yaml

from fogl.compute import pool_workers
from fogl.config import Budget, Params, PrepareConfig, calibration_data
from fogl.data.prepare import prepared_at_size
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.paper import RATIOS, sweep_groups
from fogl.experiments.pool import study_results
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "sweep_cost"
# the stages around the cells of a clean-clone `dvc repro`: generate (~1 min), prepare at both
# budgets, partition, the data reports, the ensemble stage's scoring and the tables stage
# (reports/timing.md)
DATA_STAGES_MINUTES = 3.0
_W: dict = {}


def kind(spec) -> tuple:
    return (spec.method, spec.variant, spec.scenario, spec.backbone, spec.init, spec.replica)


def _init(params_path: str, overrides: dict, prepared: str, budget: str, judged: bool) -> None:
    import torch

    torch.set_num_threads(1)
    settings = Settings.load(params_path, overrides, budget=budget)
    _W["settings"] = settings.judged() if judged else settings
    _W["data"] = Datasets.load(*PreparedRoot(Path(prepared)).folders)


def sweep_kinds() -> dict[tuple, list]:
    """A seed's cells by kind."""
    kinds = defaultdict(list)
    for cells in sweep_groups((0,)).values():
        for c in cells:
            kinds[kind(c)].append(c)
    return kinds


def timed_cell(cells: list):
    """The cell a kind is timed by: the one at the largest r (its robots' shares most unequal)."""
    return max(cells, key=lambda c: c.r)


def table_seconds(seconds: dict[str, float], pretraining: dict[str, float | None], workers: int):
    """A seed's compute per table stage, from each timed cell's seconds (by its label), its
    kind's pretraining counted once per worker in the stage that runs it."""
    timed = {k: timed_cell(cs).label for k, cs in sweep_kinds().items()}
    out = {}
    for group, cells in sweep_groups((0,)).items():
        labels = [timed[kind(c)] for c in cells]
        pre = {c.init: pretraining[timed[kind(c)]] or 0.0 for c in cells if c.init != "scratch"}
        out[group] = sum(seconds[lab] for lab in labels) + workers * sum(pre.values())
    return out


STUDY_CELLS = (
    CellSpec("fedavg", 0.0),
    CellSpec("fedavg", 1.0),
    *(CellSpec("fedavg", r, "fogl") for r, _ in RATIOS),
    CellSpec("oracle", 0.0),
)


def premise_seconds(seconds: dict[str, float]) -> float:
    """A seed's compute of the premise study from the study-budget cells' times (by label):
    FedAvg and FOGL-FedAvg at every r, the A/A replicas at IID and r = 1.0 and the Oracle."""
    fedavg = {
        0.0: seconds[CellSpec("fedavg", 0.0).label],
        1.0: seconds[CellSpec("fedavg", 1.0).label],
    }
    mid = (fedavg[0.0] + fedavg[1.0]) / 2
    total = sum(fedavg.get(r, mid) for r, _ in RATIOS) + fedavg[0.0] + fedavg[1.0]
    total += sum(seconds[CellSpec("fedavg", r, "fogl").label] for r, _ in RATIOS)
    return total + seconds[CellSpec("oracle", 0.0).label]


def focus_seconds(seconds: dict[str, float], r: float = 1.0) -> float:
    """A seed's compute of the focus experiment at ``r``: FedAvg and FOGL-FedAvg."""
    return seconds[CellSpec("fedavg", r).label] + seconds[CellSpec("fedavg", r, "fogl").label]


def _task(spec) -> tuple:
    t0 = time.perf_counter()
    run_cell(spec, _W["settings"], _W["data"])  # its accuracy is dropped unread
    first = time.perf_counter() - t0
    again = None
    if spec.init != "scratch":  # the second run reuses the worker's pretrained start model
        t1 = time.perf_counter()
        run_cell(spec, _W["settings"], _W["data"])
        again = time.perf_counter() - t1
    print(f"sweep_cost: {spec.label} {first:.1f} s" + (f" ({again:.1f} s again)" if again else ""))
    return spec, (first, again)


def parse_sets(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            sys.exit(f"--set {pair!r}: expected key=value")
        out[key] = yaml.safe_load(value)
    return out


def _time(
    specs, p: Params, overrides: dict, budget: str, workers: int, tmp: Path, judged: bool = False
) -> dict:
    """``{spec: (first run s, second run s or None)}`` at ``budget`` on the calibration draw
    (``judged``: FOGL's eliminations judged, as the premise study runs them)."""
    committed = PreparedRoot.of_budget(budget, CALIBRATION_PREPARED).path
    cfg = PrepareConfig.from_params(p, budget)
    prepared = prepared_at_size(committed, calibration_data(p), cfg, tmp / budget)
    args = (str(ROOT / "params.yaml"), overrides, str(prepared), budget, judged)
    return study_results(_task, specs, workers, _init, args, f"{budget} cells")


def time_sweep(p: Params, overrides: dict, workers: int, tmp: Path) -> dict:
    """The tables at the sweep budget: per kind its count and times; a seed's compute."""
    kinds = sweep_kinds()
    reps = sorted((timed_cell(cs) for cs in kinds.values()), key=lambda c: c.label)
    times = _time(reps, p, overrides, "sweep", workers, tmp)
    # A worker pretrains each initial model once per seed and reuses it for every kind that
    # starts from it: per initial model, the largest extra time of a first run is its cost.
    rows, cells_s, pretrain = [], 0.0, defaultdict(float)
    for spec in reps:
        first, again = times[spec]
        n = len(kinds[kind(spec)])
        per = first if again is None else again
        cells_s += per * n
        if again is not None:
            pretrain[spec.init] = max(pretrain[spec.init], first - again)
        pre = None if again is None else first - again
        rows.append({"cell": spec.label, "count": n, "seconds": per, "pretraining": pre})
    seed_s = cells_s + workers * sum(pretrain.values())
    per_table = table_seconds(
        {r["cell"]: r["seconds"] for r in rows},
        {r["cell"]: r["pretraining"] for r in rows},
        workers,
    )
    return {"kinds": rows, "seed_seconds": seed_s, "table_seconds": per_table}


def time_study(p: Params, overrides: dict, workers: int, tmp: Path) -> dict:
    """The study budget's cells: each one's time (seed 0), the FOGL cells judged as the premise
    study's are (the focus experiment's, not judged, cost a little less)."""
    times = _time(list(STUDY_CELLS), p, overrides, "study", workers, tmp, judged=True)
    seconds = {s.label: times[s][0] for s in STUDY_CELLS}
    return {
        "seconds": seconds,
        "premise_seed_seconds": premise_seconds(seconds),
        "focus_seed_seconds": focus_seconds(seconds),
    }


def estimates(record: dict, study: Budget, sweep: Budget, workers: int) -> dict:
    """Minutes of the default `dvc repro` and of the premise study (None where not timed)."""
    out = {"tables": None, "focus": None, "premise": None, "repro": None}
    if record.get("sweep"):
        out["tables"] = len(sweep.seeds) * record["sweep"]["seed_seconds"] / workers / 60
    if record.get("study"):
        s = record["study"]
        # the focus seeds side by side: ceil(seeds / workers) rounds of one seed per worker
        rounds = -(-len(study.seeds) // workers)
        out["focus"] = rounds * s["focus_seed_seconds"] / 60
        out["premise"] = len(study.seeds) * s["premise_seed_seconds"] / workers / 60
    if out["tables"] is not None and out["focus"] is not None:
        out["repro"] = DATA_STAGES_MINUTES + out["focus"] + out["tables"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], help="a param, key=value (repeatable)")
    ap.add_argument("--workers", type=int, help="default: compute.workers")
    part = ap.add_mutually_exclusive_group()
    part.add_argument("--only-sweep", action="store_true", help="time the tables' cells alone")
    part.add_argument("--only-study", action="store_true", help="time the study budget alone")
    ap.add_argument("--out", default=str(OUT), help="the report, without suffix (.md, .json)")
    args = ap.parse_args()
    overrides = parse_sets(args.set)
    p = Params.load(ROOT / "params.yaml").with_overrides(overrides)
    study, sweep = Budget.from_params(p, "study"), Budget.from_params(p, "sweep")
    workers = args.workers or pool_workers(p.section("compute").get("workers", object))
    t0 = time.perf_counter()
    record: dict = {"overrides": overrides, "workers": workers, "machine": machine()}
    with tempfile.TemporaryDirectory(prefix="sweep-cost-") as tmp:
        if not args.only_study:
            record["sweep"] = time_sweep(p, overrides, workers, Path(tmp))
        if not args.only_sweep:
            record["study"] = time_study(p, overrides, workers, Path(tmp))
    record["minutes"] = (time.perf_counter() - t0) / 60
    record["budgets"] = {b.name: {**vars(b), "seeds": list(b.seeds)} for b in (study, sweep)}
    record["estimates"] = estimates(record, study, sweep, workers)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")
    out.with_suffix(".md").write_text(report(record, args.set, out, study, sweep))
    e = record["estimates"]
    print(
        "sweep_cost: "
        + ", ".join(f"{k} {v:.1f} min" for k, v in e.items() if v is not None)
        + f" ({workers} workers)"
    )


def _minutes(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def report(record: dict, sets: list[str], out: Path, study: Budget, sweep: Budget) -> str:
    e, workers = record["estimates"], record["workers"]
    command = "python tools/sweep_cost.py" + "".join(f" --set {s}" for s in sets)
    if out != OUT:
        command += f" --out {out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}"
    lines = [
        "# What the runs cost",
        "",
        f"Command: `{command}` ({record['minutes']:.0f} min on {record['machine']}, {workers} "
        "workers, one torch thread each; times only, on the calibration draw). Study budget: "
        f"{study.text()}; sweep budget: {sweep.text()}.",
        "",
        "| run | estimated minutes |",
        "|---|---|",
        f"| the five tables' cells (sweep budget, {len(sweep.seeds)} seed(s)) | "
        f"{_minutes(e['tables'])} |",
        f"| the focus experiment (study budget, {len(study.seeds)} seeds side by side) | "
        f"{_minutes(e['focus'])} |",
        "| the data stages, the ensemble and tables stages (allowance) | "
        f"{DATA_STAGES_MINUTES:.1f} |",
        f"| **the default `dvc repro`** | **{_minutes(e['repro'])}** |",
        f"| **the premise study** (study budget, {len(study.seeds)} seeds) | "
        f"**{_minutes(e['premise'])}** |",
    ]
    if record.get("study"):
        s = record["study"]
        lines += [
            "",
            "Study-budget cells (seed 0): "
            + ", ".join(
                f"`{label.replace('|', ' · ')}` {sec:.0f} s" for label, sec in s["seconds"].items()
            )
            + f"; a seed of the premise study {s['premise_seed_seconds']:.0f} s, of the focus "
            f"experiment {s['focus_seed_seconds']:.0f} s.",
        ]
    if record.get("sweep"):
        w = record["sweep"]
        lines += [
            "",
            f"The tables at the sweep budget: **a seed {w['seed_seconds']:.0f} s of compute**; "
            "per table stage: "
            + ", ".join(f"{g} {v:.0f} s" for g, v in w["table_seconds"].items())
            + ". One cell per kind, timed; a seed's compute is each kind's time times its "
            "count; Exp 4's pretraining (per initial model, the largest extra time of a first "
            "run) is counted once per worker.",
            "",
            "| kind (cell timed) | cells a seed | seconds a cell | pretraining (s) | seconds a "
            "seed |",
            "|---|---|---|---|---|",
        ]
        for k in sorted(w["kinds"], key=lambda k: -k["count"] * k["seconds"]):
            pre = "" if k["pretraining"] is None else f"{k['pretraining']:.1f}"
            label = k["cell"].replace("|", " · ")  # a "|" would split the Markdown cell
            lines.append(
                f"| `{label}` | {k['count']} | {k['seconds']:.1f} | {pre} | "
                f"{k['count'] * k['seconds']:.0f} |"
            )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
