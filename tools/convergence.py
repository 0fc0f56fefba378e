"""Convergence study: test accuracy against the round budget for Oracle, FedAvg IID and FedAvg
r = 1.0, written to reports/convergence.md (+ .json, and reports/figures/convergence.png).

    python tools/convergence.py                      # budgets 1x, 2x, 4x train.rounds, all seeds
    python tools/convergence.py --budgets 6 12 24 48 --seeds 0 1 2

Each budget R is its own run (train.rounds = R) whose learning-rate decay per round is scaled so
that the whole schedule decays as much as the default one does over train.rounds
(lr_decay ** (train.rounds / R)): a longer budget is the same schedule, stretched. Every run
records its test accuracy every round, so the figure also shows each curve. The table gives each
budget's final accuracy (mean over the seeds ± 95% interval) and the gain per doubling, paired
by seed.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from fogl.experiments import CellSpec, run_cell
from fogl.experiments.pool import STUDY, run_study
from fogl.experiments.settings import Settings
from fogl.reporting.figures import learning_curves
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "convergence"
FIG = ROOT / "reports" / "figures" / "convergence.png"
CELLS = {
    "Oracle": CellSpec("oracle", 0.0),
    "FedAvg IID": CellSpec("fedavg", 0.0),
    "FedAvg r=1.0": CellSpec("fedavg", 1.0),
}


def budget_overrides(base: Settings, rounds: int) -> dict:
    """The params of a budget of ``rounds`` rounds: the default schedule, stretched."""
    decay = base.train.lr_decay ** (base.rounds / rounds)
    cap = min(base.fogl.step1_max_rounds, rounds - 1)
    return {"train.rounds": rounds, "train.lr_decay": decay, "fogl.step1_max_rounds": cap}


def _task(task: tuple) -> tuple[tuple, dict]:
    name, rounds, seed = task
    base = Settings.load(STUDY["params"])
    settings = Settings.load(STUDY["params"], budget_overrides(base, rounds))
    spec = replace(CELLS[name], seed=seed)
    res = run_cell(spec, settings, STUDY["data"])
    return task, {"accuracy": res.accuracy, "history": res.history, "seconds": res.seconds}


def main() -> None:
    base = Settings.load(ROOT / "params.yaml")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budgets", type=int, nargs="+", default=[base.rounds * k for k in (1, 2, 4)])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(base.seeds))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    tasks = [
        (n, r, s) for r in sorted(args.budgets, reverse=True) for n in CELLS for s in args.seeds
    ]
    results, minutes = run_study(_task, tasks, args.workers, "convergence", ROOT)
    budgets = sorted(args.budgets)
    command = (
        f"python tools/convergence.py --budgets {' '.join(map(str, budgets))} --seeds "
        f"{' '.join(map(str, args.seeds))}"
    )
    lines = [
        "# Convergence: accuracy against the round budget",
        "",
        f"Command: `{command}` ({minutes:.0f} min on {machine()}). Local epochs per round: "
        f"{base.train.epochs}; learning rate {base.train.lr:g}, decayed per round by "
        f"lr_decay ** ({base.rounds} / R) (train.lr_decay = {base.train.lr_decay:g} at "
        f"R = {base.rounds}). Final test accuracy (%), mean over seeds {args.seeds} ± 95% interval;"
        " a gain is paired by seed.",
        "",
        "| cell | "
        + " | ".join(f"R = {r}" for r in budgets)
        + " | "
        + " | ".join(f"gain {a} -> {b}" for a, b in zip(budgets, budgets[1:]))
        + " |",
        "|---|" + "---|" * (2 * len(budgets) - 1),
    ]
    summary = {}
    for name in CELLS:
        finals = {r: [results[(name, r, s)]["accuracy"] for s in args.seeds] for r in budgets}
        gains = [mean_ci(np.subtract(finals[b], finals[a])) for a, b in zip(budgets, budgets[1:])]
        summary[name] = {
            "final": {r: finals[r] for r in budgets},
            "gains": [(g.mean, g.half_width) for g in gains],
        }
        lines.append(
            f"| {name} | "
            + " | ".join(mean_ci(finals[r]).text() for r in budgets)
            + " | "
            + " | ".join(g.text() for g in gains)
            + " |"
        )
    longest = budgets[-1]
    curves = {
        f"{name} (R = {longest})": [results[(name, longest, s)]["history"] for s in args.seeds]
        for name in CELLS
    }
    learning_curves(curves, FIG, title=f"Test accuracy per round, budget R = {longest}")
    lines += ["", "![curves at the longest budget](figures/convergence.png)"]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    raw = {f"{n}|R={r}|seed={s}": v for (n, r, s), v in results.items()}
    OUT.with_suffix(".json").write_text(
        json.dumps({"command": command, "summary": summary, "runs": raw}, indent=1) + "\n"
    )
    iid = summary["FedAvg IID"]["gains"]
    print(
        f"convergence: {len(tasks)} runs in {minutes:.0f} min; FedAvg IID gain per doubling "
        + ", ".join(f"{m:+.1f}" for m, _ in iid)
        + f" points; report {OUT.with_suffix('.md')}"
    )


if __name__ == "__main__":
    main()
