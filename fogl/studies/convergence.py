"""The convergence study: what the study budget loses against twice its rounds, paired by seed,
for FedAvg IID and FedAvg r = 1.0, on the calibration draw.

Each budget R is its own run (``study_budget.rounds = R``) whose learning-rate decay per round
is scaled so that the whole schedule decays as much as the study budget's does over its rounds
(``lr_decay ** (rounds / R)``): a longer budget is the same schedule, stretched; FOGL's Step-1
cap follows its rule (``fogl.step1_max_share`` of R). Every run records its test accuracy every
``evaluate_every`` rounds, so the figure also shows each curve. The report gives each budget's
final accuracy (mean over the seeds ± 95% interval), what the study budget loses against the
longer one (paired by seed), and, per budget, the skew gap the calibration targets read (FedAvg
IID minus FedAvg r = 1.0).

A task is ``(cell name, rounds, seed)``; the cells are kept in the cell cache, so the study
budget's FedAvg cells are the calibration study's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..experiments.settings import Settings
from ..experiments.spec import CellSpec
from ..reporting.intervals import Interval, mean_ci
from .common import StudyContext, epochs_text, interval_text, outcome, write_files

COMMAND = "dvc repro studies/dvc.yaml:convergence"
CELLS = {
    "FedAvg IID": CellSpec("fedavg", 0.0),
    "FedAvg r=1.0": CellSpec("fedavg", 1.0),
}
MULTIPLES = (1, 2)  # the budgets: the study budget's rounds times these
# the gaps the calibration targets read, per budget: (label, cell, minus cell)
GAPS = (("FedAvg IID minus FedAvg r=1.0", "FedAvg IID", "FedAvg r=1.0"),)


def budget_overrides(base: Settings, rounds: int) -> dict:
    """The params of a budget of ``rounds`` rounds: the base budget's schedule, stretched."""
    decay = base.train.lr_decay ** (base.rounds / rounds)
    section = f"{base.budget}_budget"
    return {f"{section}.rounds": rounds, f"{section}.lr_decay": decay}


def budgets(base: Settings) -> list[int]:
    """The budget's rounds and its multiples (:data:`MULTIPLES`)."""
    return [base.rounds * k for k in MULTIPLES]


def study_tasks(seeds: Sequence[int], rounds: Sequence[int]) -> list[tuple]:
    """Every run, the longest budgets first."""
    return [(n, r, s) for r in sorted(rounds, reverse=True) for n in CELLS for s in seeds]


def run_task(context: StudyContext, task: tuple) -> dict:
    """One cell at one budget, from the cell cache where it was run before."""
    name, rounds, seed = task
    overrides = budget_overrides(context.settings(), rounds)
    return outcome(context.cell(replace(CELLS[name], seed=seed), overrides))


def summarize(results: dict, seeds: Sequence[int], rounds: Sequence[int]) -> dict:
    """Per cell: the final accuracy per budget and seed, and each longer budget's gain over the
    default (paired by seed, mean and 95% half-width); per budget, the calibration gaps."""
    default, longer = rounds[0], rounds[1:]
    cells = {}
    for name in CELLS:
        finals = {r: [results[(name, r, s)]["accuracy"] for s in seeds] for r in rounds}
        gains = {r: np.subtract(finals[r], finals[default]).tolist() for r in longer}
        cells[name] = {
            "final": {str(r): finals[r] for r in rounds},
            "gain_over_default": {
                str(r): _iv(mean_ci(g)) | {"per_seed": g} for r, g in gains.items()
            },
        }
    gaps = {}
    for label, a, b in GAPS:
        per_budget = {}
        for r in rounds:
            d = np.subtract(cells[a]["final"][str(r)], cells[b]["final"][str(r)]).tolist()
            per_budget[str(r)] = _iv(mean_ci(d)) | {"per_seed": d}
        gaps[label] = per_budget
    return {"cells": cells, "gaps": gaps}


def _iv(iv) -> dict:
    return {"mean": iv.mean, "half_width": iv.half_width, "n": iv.n}


def _text(d: dict) -> str:
    return interval_text(Interval(d["mean"], d["half_width"], d["n"]))


def report(
    results: dict,
    seeds: Sequence[int],
    rounds: Sequence[int],
    base: Settings,
    minutes: float,
    machine: str,
    markdown: Path,
    json_path: Path,
    figure: Path,
    draw_seed: int,
) -> str:
    """reports/convergence.md, its JSON and the curves at the longest budget; returns the
    Markdown."""
    from ..reporting.figures import learning_curves

    rounds = sorted(rounds)
    summary = summarize(results, seeds, rounds)
    default, longer = rounds[0], rounds[1:]
    train = base.train
    lines = [
        "# Convergence: what the study budget loses",
        "",
        f"Command: `{COMMAND}` ({len(results)} runs; {minutes:.0f} min on {machine}).",
        "",
        f"On the calibration draw (generator seed {draw_seed}, `calibration.generate_seed`), "
        "never the tables' benchmark. Budgets R = "
        + ", ".join(str(r) for r in rounds)
        + f" rounds: the study budget ({base.rounds} rounds of {epochs_text(train.epochs)} at "
        f"{base.model.image_size} px) and "
        + ", ".join(f"{k}x" for k in MULTIPLES[1:])
        + " its rounds, each with the study budget's schedule stretched: learning rate "
        f"{train.lr:g}, decayed per round by lr_decay ** ({base.rounds} / R) (lr_decay = "
        f"{train.lr_decay:g} at R = {base.rounds}), so every budget decays as much over its "
        "whole run. Final test accuracy (%), mean over seeds "
        f"{list(seeds)} ± 95% interval; a gain or a gap is paired by seed.",
        "",
        "| cell | "
        + " | ".join(f"R = {r}" for r in rounds)
        + " | "
        + " | ".join(f"R = {r} minus R = {default}" for r in longer)
        + " |",
        "|---|" + "---|" * (len(rounds) + len(longer)),
    ]
    for name in CELLS:
        c = summary["cells"][name]
        lines.append(
            f"| {name} | "
            + " | ".join(interval_text(mean_ci(c["final"][str(r)])) for r in rounds)
            + " | "
            + " | ".join(_text(c["gain_over_default"][str(r)]) for r in longer)
            + " |"
        )
    lines += [
        "",
        "The calibration targets' gaps at each budget (points, paired by seed):",
        "",
        "| gap | " + " | ".join(f"R = {r}" for r in rounds) + " |",
        "|---|" + "---|" * len(rounds),
    ]
    for label, _, _ in GAPS:
        g = summary["gaps"][label]
        lines.append(f"| {label} | " + " | ".join(_text(g[str(r)]) for r in rounds) + " |")
    longest = rounds[-1]
    curves = {
        f"{name} (R = {longest})": [results[(name, longest, s)]["history"] for s in seeds]
        for name in CELLS
    }
    learning_curves(curves, figure, title=f"Test accuracy per round, budget R = {longest}")
    rel = Path("figures") / figure.name
    lines += ["", f"![curves at the longest budget]({rel.as_posix()})"]
    iid = summary["cells"]["FedAvg IID"]["gain_over_default"]
    lines += [
        "",
        "convergence: FedAvg IID gains "
        + ", ".join(f"{_text(iid[str(r)])} points at R = {r}" for r in longer)
        + f" over the study budget's R = {default}",
    ]
    text = "\n".join(lines) + "\n"
    runs = {f"{n}|R={r}|seed={s}": res for (n, r, s), res in sorted(results.items())}
    record = {
        "command": COMMAND,
        "generate_seed": draw_seed,
        "seeds": list(seeds),
        "budgets": rounds,
        "default_rounds": default,
        "minutes": minutes,
        "summary": summary,
        "runs": runs,
    }
    write_files(markdown, json_path, text, record)
    return text
