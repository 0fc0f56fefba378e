"""Knowledge distillation and BatchNorm: Table IV's FedDistill and FedDfusion rows with the
server's distillation run with BatchNorm frozen (``distill.batchnorm: frozen``, the default: the
robots' running statistics kept) and in train mode (``train``: the server's Jacquard batches
update them). Written to reports/kd_batchnorm.md (+ .json).

    python tools/kd_batchnorm.py                    # both KD rows, Table IV's five columns
    python tools/kd_batchnorm.py --r 0 1 --seeds 0 1 2 3 4

Every run is a Table IV cell (the Jacquard-like set on the server) at the default params but
``distill.batchnorm``. The two modes run on the same seeds, so each seed's difference is paired
(the same partition, start model, training draws and test images); the report gives each mode's
mean and the mean paired difference, each ± its 95% interval.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fogl.experiments import CellSpec, build_run
from fogl.experiments.paper import RATIOS
from fogl.experiments.pool import STUDY, run_study
from fogl.experiments.settings import Settings
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "kd_batchnorm"
MODES = ("frozen", "train")
ROWS = {"feddistill": "FedDistill", "feddf": "FedDfusion"}


def _task(task: tuple) -> tuple[tuple, dict]:
    method, r, mode, seed = task
    settings = Settings.load(STUDY["params"], {"distill.batchnorm": mode}, budget="sweep")
    run = build_run(CellSpec(method, r, scenario="jacquard", seed=seed), settings, STUDY["data"])
    res = run.execute()
    return task, {
        "accuracy": res.accuracy,
        "start": res.start_accuracy,
        "n_test": res.n_test,
        "seconds": res.seconds,
    }


def main() -> None:
    base = Settings.load(ROOT / "params.yaml", budget="sweep")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--methods", nargs="+", default=list(ROWS), choices=list(ROWS))
    ap.add_argument("--r", type=float, nargs="+", default=[r for r, _ in RATIOS])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(base.seeds))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    tasks = [(m, r, b, s) for m in args.methods for r in args.r for b in MODES for s in args.seeds]
    results, minutes = run_study(_task, tasks, args.workers, "kd batchnorm", ROOT, "sweep")
    command = (
        f"python tools/kd_batchnorm.py --methods {' '.join(args.methods)} --r "
        f"{' '.join(f'{r:g}' for r in args.r)} --seeds {' '.join(map(str, args.seeds))}"
    )
    n_test = next(iter(results.values()))["n_test"]
    lines = [
        "# Knowledge distillation with BatchNorm frozen or in train mode (Table IV's KD rows)",
        "",
        f"Command: `{command}` ({minutes:.0f} min on {machine()}). Table IV cells (the "
        f"Jacquard-like set on the server; {base.distill.steps} distillation steps of batch "
        f"{base.distill.batch_size} a round), default params but `distill.batchnorm`. Test "
        f"accuracy (%) on {n_test} images, mean over seeds {args.seeds} ± 95% interval; "
        "*train − frozen*: the mean of each seed's paired difference. A difference is a finding "
        "only where its interval excludes 0.",
        "",
        "| row | column | frozen (default) | train | train − frozen |",
        "|---|---|---|---|---|",
    ]
    pooled = []
    for m in args.methods:
        for r in args.r:
            acc = {b: [results[(m, r, b, s)]["accuracy"] for s in args.seeds] for b in MODES}
            diff = [t - f for t, f in zip(acc["train"], acc["frozen"])]
            pooled.append(diff)
            column = dict(RATIOS).get(r, f"r={r:g}")
            lines.append(
                f"| {ROWS[m]} | {column} | {mean_ci(acc['frozen']).text()} "
                f"| {mean_ci(acc['train']).text()} | {mean_ci(diff).text()} |"
            )
    # over the cells: each seed's difference averaged over the rows and columns, then over seeds
    per_seed = [sum(d[k] for d in pooled) / len(pooled) for k in range(len(args.seeds))]
    lines += [
        "",
        f"Over all {len(pooled)} entries (each seed's mean difference, then over the seeds): "
        f"train − frozen = {mean_ci(per_seed).text()} points.",
    ]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    raw = {f"{m}|r={r:g}|{b}|seed={s}": v for (m, r, b, s), v in results.items()}
    OUT.with_suffix(".json").write_text(
        json.dumps({"command": command, "runs": raw}, indent=1) + "\n"
    )
    print(f"kd batchnorm: {len(tasks)} runs in {minutes:.0f} min; report {OUT}.md")


if __name__ == "__main__":
    main()
