"""Exp 5's regression backbones (AlexNet, ResNet-50): does their Oracle learn at the sweep
budget, which Table VI runs at, and at what budget? On the calibration draw, so the regressors'
budget is chosen without the tables' benchmark.

Each run is Table VI's Oracle cell at IID (central training on all robots' training images for
rounds x local epochs epochs; it uses no server data, so the calibration draw, which has no
Jacquard set, is all it needs) at the sweep budget with its rounds (``sweep_budget.rounds``) and
the regressors' local epochs (``regressors.local_epochs``) set, the rest at the default params.
The budgets: Table VI's (the sweep budget's rounds, the regressors' epochs), a third of its
rounds (at least 2) and three times its local epochs. A cell also scores its untrained start
model, so a run that did not learn shows as one. The budget is chosen from the Oracle alone (the
target: at least 50 %), never from how a federated method compares with another.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from ..experiments.paper import TABLES, cell_for
from ..experiments.settings import Settings
from ..experiments.spec import CellSpec
from ..reporting.intervals import Interval, mean_ci
from .common import AtLeast, StudyContext, interval_text, outcome, reading, write_files

COMMAND = "dvc repro studies/dvc.yaml:backbone_budget"
BACKBONES = ("alexnet", "resnet50")
TARGET = AtLeast(50.0)  # the Oracle's accuracy (%) a regressor's budget must reach
TABLE_VI = next(t for t in TABLES if t.number == 6)


def oracle_cell(backbone: str) -> CellSpec:
    """Table VI's Oracle cell of ``backbone`` (its IID column)."""
    column = next(c for c in TABLE_VI.columns if c.backbone == backbone and c.r == 0)
    spec = cell_for(TABLE_VI, "Oracle", column)
    assert spec is not None  # the paper has Table VI's Oracle at IID
    return spec


Budget = tuple[int, int]  # (rounds, local epochs)


def budgets(base: Settings) -> list[Budget]:
    """A third of Table VI's rounds (at least 2), Table VI's and three times its local epochs,
    each once."""
    rounds, epochs = base.rounds, base.regressor_train.epochs
    out: list[Budget] = []
    for b in ((max(2, rounds // 3), epochs), (rounds, epochs), (rounds, 3 * epochs)):
        if b not in out:
            out.append(b)
    return out


def budget_overrides(base: Settings, budget: Budget) -> dict:
    """The params of a regressors' budget: the budget's rounds and ``regressors.local_epochs``."""
    rounds, epochs = budget
    return {f"{base.budget}_budget.rounds": rounds, "regressors.local_epochs": epochs}


def study_tasks(seeds: Sequence[int], all_budgets: Sequence[Budget]) -> list[tuple]:
    """Every run, the longest first (ResNet-50 before AlexNet at a budget), so a pool's workers
    end together."""
    tasks = [(b, k, s) for k in all_budgets for b in BACKBONES for s in seeds]
    cost = {"alexnet": 1.0, "resnet50": 2.5}
    return sorted(tasks, key=lambda t: -t[1][0] * t[1][1] * cost.get(t[0], 1.0))


def run_task(context: StudyContext, task: tuple) -> dict:
    backbone, budget, seed = task
    overrides = budget_overrides(context.settings(), tuple(budget))
    return outcome(context.cell(replace(oracle_cell(backbone), seed=seed), overrides))


def summarize(results: dict, seeds: Sequence[int], all_budgets: Sequence[Budget]) -> list[dict]:
    """One row per backbone and budget: the Oracle over the seeds, the start model, the seeds
    that did not train, the target's reading and one run's mean wall time."""
    rows = []
    for b in BACKBONES:
        for k in all_budgets:
            runs = [results[(b, k, s)] for s in seeds]
            iv = mean_ci(r["accuracy"] for r in runs)
            rows.append(
                {
                    "backbone": b,
                    "rounds": k[0],
                    "local_epochs": k[1],
                    "oracle": {"mean": iv.mean, "half_width": iv.half_width, "n": iv.n},
                    "per_seed": {str(s): r["accuracy"] for s, r in zip(seeds, runs)},
                    "start": mean_ci(r["start_accuracy"] for r in runs).mean,
                    "not_trained": [s for s, r in zip(seeds, runs) if not r["trained"]],
                    "reading": reading(TARGET, iv),
                    "minutes": sum(r["seconds"] for r in runs) / len(runs) / 60,
                }
            )
    return rows


def report(
    results: dict,
    seeds: Sequence[int],
    all_budgets: Sequence[Budget],
    base: Settings,
    minutes: float,
    machine: str,
    markdown: Path,
    json_path: Path,
    draw_seed: int,
) -> str:
    """reports/backbone_budget.md and its JSON; returns the Markdown."""
    rows = summarize(results, seeds, all_budgets)
    m = base.model
    default = (base.rounds, base.regressor_train.epochs)
    n_test = next(iter(results.values()))["n_test"]
    lines = [
        "# Exp 5's regression backbones: Oracle accuracy against the budget",
        "",
        f"Command: `{COMMAND}` ({len(results)} runs; {minutes:.0f} min on {machine}).",
        "",
        f"On the calibration draw (generator seed {draw_seed}, `calibration.generate_seed`), "
        "never the tables' benchmark. Table VI's Oracle cell at IID (central training on every "
        f"robot's training images for rounds x epochs epochs at batch "
        f"{base.regressor_train.batch_size}, learning rate {base.train.lr:g} x "
        f"{base.train.lr_decay:g} per round; AlexNet's hidden layers {m.alexnet_hidden} wide at "
        f"{m.alexnet_input_px} px, ResNet-50's bottleneck width {m.resnet50_width} at "
        f"{m.resnet50_input_px} px). Test accuracy (%) on {n_test} images, mean over seeds "
        f"{list(seeds)} ± 95% interval; *start*: the untrained start model; *not trained*: "
        "seeds whose final accuracy is no better than the start's; minutes: one run's wall "
        f"time. The default budget ({default[0]} x {default[1]}, `regressors.*`) is marked. "
        f"Target: the Oracle {TARGET.describe()} %, read as the calibration's targets are "
        "(by the mean, *met by the mean only* where the interval reaches below).",
        "",
        "| backbone | rounds x epochs | Oracle (%) | start (%) | not trained | target "
        f"{TARGET.describe()} | minutes |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        k = (r["rounds"], r["local_epochs"])
        mark = " (default)" if k == default else ""
        iv = r["oracle"]
        lines.append(
            f"| {r['backbone']} | {k[0]} x {k[1]}{mark} | "
            f"{interval_text(_interval(iv))} | {r['start']:.2f} | "
            f"{', '.join(map(str, r['not_trained'])) or '-'} | {r['reading']} | "
            f"{r['minutes']:.1f} |"
        )
    text = "\n".join(lines) + "\n"
    record = {
        "command": COMMAND,
        "generate_seed": draw_seed,
        "seeds": list(seeds),
        "budgets": [list(k) for k in all_budgets],
        "default_budget": list(default),
        "minutes": minutes,
        "rows": rows,
        "runs": {f"{b}|{k[0]}x{k[1]}|seed={s}": v for (b, k, s), v in sorted(results.items())},
    }
    write_files(markdown, json_path, text, record)
    return text


def _interval(d: dict) -> Interval:
    return Interval(d["mean"], d["half_width"], d["n"])
