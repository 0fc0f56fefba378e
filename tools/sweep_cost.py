"""What the table sweep costs at a set of params, estimated from one timed cell per kind, written
to reports/sweep_cost.md (+ .json).

    python tools/sweep_cost.py                                      # params.yaml as it is
    python tools/sweep_cost.py --set prepare.size_px=24 --set train.local_epochs=2

A cell's kind is everything but its non-IID ratio and seed (method, variant, server scenario,
backbone, initial model, replica): the cells of a kind train the same models on the same number
of images, so they cost about the same. One cell of each kind runs (the one at the largest r),
one per worker process with one torch thread, as the sweep runs them; a seed's estimate is the
sum over the kinds of that time times the kind's count. Exp 4's pretraining, which a sweep
worker computes once per (initial model, seed) and reuses, is timed apart (the same cell twice
in one process) and counted once per worker. The tables' wall time is the seeds' compute over
the workers (the cell stages keep every worker busy).

It reports times only, never an accuracy: a budget can be weighed with it while the benchmark is
calibrated without showing any method's result. It reads the tables' prepared data
(data/prepared, from `dvc repro prepare`); where ``prepare.size_px`` is set to another size it
prepares the raw data at that size into a temporary folder first.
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
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.prepare import prepared_at_size
from fogl.experiments import Datasets, run_cell
from fogl.experiments.paper import sweep_groups
from fogl.experiments.pool import study_results
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "sweep_cost"
_W: dict = {}


def kind(spec) -> tuple:
    return (spec.method, spec.variant, spec.scenario, spec.backbone, spec.init, spec.replica)


def _init(params_path: str, overrides: dict, prepared: str) -> None:
    import torch

    torch.set_num_threads(1)
    root = Path(prepared)
    _W["settings"] = Settings.load(params_path, overrides)
    _W["data"] = Datasets.load(root / "cornell", root / "jacquard", root / "cornell-heldout")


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


def render(path: Path) -> None:
    """Write the Markdown report again from its JSON (``--render``)."""
    d = json.loads(path.read_text())
    lookup = {s.label: s for cs in sweep_kinds().values() for s in cs}
    rows = [(lookup[k["cell"]], k["count"], k["seconds"], k["pretraining"]) for k in d["kinds"]]
    write_report(
        rows,
        d["overrides"],
        d["seed_seconds"],
        d["pretraining_seconds"],
        d["seeds"],
        d["cell_minutes"],
        d["workers"],
        d.get("minutes", float("nan")),
        path.with_suffix(""),
        d.get("machine"),
    )


def _task(spec) -> tuple:
    t0 = time.perf_counter()
    run_cell(spec, _W["settings"], _W["data"])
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], help="a param, key=value (repeatable)")
    ap.add_argument("--workers", type=int, help="default: compute.workers")
    ap.add_argument("--prepared", default=str(ROOT / "data" / "prepared"), help="prepared data")
    ap.add_argument("--only", help="time only the kinds whose cell label contains this")
    ap.add_argument("--out", default=str(OUT), help="the report, without suffix (.md, .json)")
    ap.add_argument("--render", help="only write the Markdown report again from this JSON")
    args = ap.parse_args()
    overrides = parse_sets(args.set)
    params = ROOT / "params.yaml"
    p = Params.load(params).with_overrides(overrides)
    settings = Settings.from_params(p)
    if args.workers is None:
        args.workers = pool_workers(p.section("compute").get("workers", object))
    if args.render:
        render(Path(args.render))
        return
    kinds = sweep_kinds()
    reps = sorted((timed_cell(cs) for cs in kinds.values()), key=lambda c: c.label)
    if args.only:
        reps = [c for c in reps if args.only in c.label]
    with tempfile.TemporaryDirectory(prefix="sweep-cost-") as tmp:
        prepared = prepared_at_size(
            Path(args.prepared), DataConfig.from_params(p), PrepareConfig.from_params(p), Path(tmp)
        )
        t0 = time.perf_counter()
        times = study_results(
            _task, reps, args.workers, _init, (str(params), overrides, str(prepared)), "cells"
        )
        minutes = (time.perf_counter() - t0) / 60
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
        rows.append((spec, n, per, None if again is None else first - again))
    pretrain_s = sum(pretrain.values())
    seed_s = cells_s + args.workers * pretrain_s
    n_seeds = len(settings.seeds)
    wall = n_seeds * seed_s / args.workers / 60
    if args.only:
        sys.exit(
            f"sweep_cost: only the kinds matching {args.only!r}, not a whole seed: "
            f"{seed_s:.0f} s ({', '.join(f'{s.label} {per:.1f} s' for s, _, per, _ in rows)})"
        )
    write_report(
        rows, overrides, seed_s, pretrain_s, n_seeds, wall, args.workers, minutes, Path(args.out)
    )
    print(
        f"sweep_cost: {len(reps)} kinds, {sum(len(v) for v in kinds.values())} cells a seed: "
        f"{seed_s:.0f} s of compute a seed; {n_seeds} seeds on {args.workers} workers "
        f"{wall:.1f} min of cells"
    )


def write_report(
    rows,
    overrides,
    seed_s,
    pretrain_s,
    n_seeds,
    wall,
    workers,
    minutes,
    out: Path = OUT,
    where: str | None = None,
) -> None:
    where = where or machine()
    per_table = table_seconds(
        {s.label: per for s, _, per, _ in rows}, {s.label: pre for s, _, _, pre in rows}, workers
    )
    sets = " ".join(f"--set {k}={v}" for k, v in overrides.items())
    if out != OUT:
        sets += f" --out {out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}"
    lines = [
        "# What the table sweep costs",
        "",
        f"Command: `python tools/sweep_cost.py{' ' + sets if sets else ''}` ({minutes:.0f} min "
        f"on {where}, {workers} workers, one torch thread each). One cell per kind, timed; "
        "a seed's compute is each kind's time times its count; Exp 4's pretraining (per initial "
        "model, the largest extra time of a first run) is counted once per worker.",
        "",
        f"**A seed: {seed_s:.0f} s of compute; {n_seeds} seeds on {workers} workers: "
        f"{wall:.1f} min of table cells** (the data stages, the focus experiment and the "
        "tables stage come on top). Per table stage, a seed: "
        + ", ".join(f"{g} {v:.0f} s" for g, v in per_table.items())
        + ".",
        "",
        "| kind (cell timed) | cells a seed | seconds a cell | pretraining (s) | seconds a seed |",
        "|---|---|---|---|---|",
    ]
    for spec, n, per, pre in sorted(rows, key=lambda r: -r[1] * r[2]):
        pre_text = "" if pre is None else f"{pre:.1f}"
        label = spec.label.replace("|", " · ")  # a "|" would split the Markdown cell
        lines.append(f"| `{label}` | {n} | {per:.1f} | {pre_text} | {n * per:.0f} |")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(
        json.dumps(
            {
                "overrides": overrides,
                "seed_seconds": seed_s,
                "pretraining_seconds": pretrain_s,
                "seeds": n_seeds,
                "workers": workers,
                "cell_minutes": wall,
                "minutes": minutes,
                "machine": where,
                "table_seconds": per_table,
                "kinds": [
                    {"cell": s.label, "count": n, "seconds": per, "pretraining": pre}
                    for s, n, per, pre in rows
                ],
            },
            indent=1,
        )
        + "\n"
    )


if __name__ == "__main__":
    main()
