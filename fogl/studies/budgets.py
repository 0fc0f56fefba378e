"""How the two budgets are chosen, on the calibration draw and from baseline figures alone: every
candidate tried, its Oracle and FedAvg (IID and r = 1.0) over its seeds, its cells' times, the
estimated minutes of the premise study and of the default `dvc repro`, and the stated rules.

*The study budget.* Admissible: the premise study (FedAvg and FOGL-FedAvg at five r, the Oracle
and two A/A replicas, over :data:`STUDY_SEEDS` seeds) is estimated at no more than
:data:`PREMISE_MINUTES` on the two-core Intel machine, and FedAvg IID is at least the Oracle minus
:data:`CONVERGED_WITHIN` points. Chosen: the admissible candidate whose paired drop FedAvg IID
minus FedAvg r = 1.0 (mean over its seeds) is closest to the paper's 37.81, the cheaper on a tie;
if none is admissible, the candidate within the time cap with FedAvg IID closest to its Oracle.
A FOGL cell's time is a time only: its accuracy is never read.

*The sweep budget.* The candidate with the highest FedAvg IID (mean over its seeds) whose default
`dvc repro` (the five tables over the sweep seeds, the focus experiment at the study budget over
its seeds, the data stages) is estimated at no more than :data:`REPRO_MINUTES` on that machine;
if none is, the candidate whose default `dvc repro` is estimated shortest (the report gives by
how much it is over).

Times are measured here and carried to the Intel machine by :data:`INTEL_PER_HERE` where the
machines differ (the record says which). A cell's time comes from the candidate's own timed cells
(`tools/scale_check.py --time-fogl`); the tables' compute at a sweep candidate scales the timed
sweep (`tools/sweep_cost.py`) by the candidate's FedAvg cell time over the timed sweep's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..reporting.intervals import mean_ci

PAPER_DROP = 37.81  # Table II: FedAvg IID 92.16 minus r = 1.0 54.35
PREMISE_MINUTES = 75.0
REPRO_MINUTES = 60.0
CONVERGED_WITHIN = 15.0  # FedAvg IID >= Oracle - this (converged enough for skew to show)
STUDY_SEEDS = 5  # the fewest the premise study runs over
WORKERS = 2  # the two-core machine's pool
DATA_STAGES_MINUTES = 3.0  # tools/sweep_cost.py's allowance for the stages around the cells
CELLS_PREMISE = {"fedavg": 7, "fogl": 5, "oracle": 1}  # a premise seed's cells, by kind
CELLS_FOCUS = {"fedavg": 1, "fogl": 1}  # a focus seed's cells


@dataclass(frozen=True)
class Candidate:
    name: str
    role: str  # study | sweep
    seeds: tuple[int, ...]
    oracle: tuple[float, ...]
    fedavg_iid: tuple[float, ...]
    fedavg_r1: tuple[float, ...]
    seconds: dict  # here: mean seconds of a cell, by kind (oracle, fedavg, fogl)
    generator: str = "as committed"

    @classmethod
    def from_record(cls, d: dict) -> Candidate:
        return cls(
            d["name"],
            d["role"],
            tuple(d["seeds"]),
            tuple(d["oracle"]),
            tuple(d["fedavg_iid"]),
            tuple(d["fedavg_r1"]),
            dict(d["seconds"]),
            d.get("generator", "as committed"),
        )

    @property
    def drop(self) -> list[float]:
        return [a - b for a, b in zip(self.fedavg_iid, self.fedavg_r1)]

    def mean(self, key: str) -> float:
        values = self.drop if key == "drop" else getattr(self, key)
        return mean_ci(values).mean

    def converged(self) -> bool:
        return self.mean("fedavg_iid") >= self.mean("oracle") - CONVERGED_WITHIN


def _seconds(c: Candidate, cells: dict) -> float | None:
    if any(c.seconds.get(k) is None for k in cells):
        return None
    return sum(n * c.seconds[k] for k, n in cells.items())


def premise_minutes(c: Candidate, factor: float, seeds: int = STUDY_SEEDS) -> float | None:
    """The premise study at ``c`` over ``seeds`` seeds on the two workers, on the Intel
    machine (``factor``: its time per time here)."""
    s = _seconds(c, CELLS_PREMISE)
    return None if s is None else factor * seeds * s / WORKERS / 60


def focus_minutes(c: Candidate, factor: float, seeds: int = STUDY_SEEDS) -> float | None:
    """The focus experiment at ``c``: its seeds side by side on the two workers."""
    s = _seconds(c, CELLS_FOCUS)
    return None if s is None else factor * math.ceil(seeds / WORKERS) * s / 60


def seeds_for(c: Candidate, factor: float) -> int:
    """The premise study's seeds at ``c``: as many as its time cap allows, at least
    :data:`STUDY_SEEDS`; the focus experiment runs over the same."""
    per_seed = premise_minutes(c, factor, seeds=1)
    return max(STUDY_SEEDS, int(PREMISE_MINUTES // per_seed)) if per_seed else STUDY_SEEDS


def tables_minutes(c: Candidate, timed: dict, factor: float, seeds: int) -> float:
    """The five tables at ``c`` over ``seeds`` seeds: the timed sweep's compute a seed
    (``timed``) scaled by ``c``'s FedAvg cell over that of the candidate the sweep was timed at,
    both as the candidates' records timed them."""
    scale = c.seconds["fedavg"] / timed["fedavg_seconds"]
    return factor * seeds * timed["seed_seconds"] * scale / WORKERS / 60


def choose_study(cands: Sequence[Candidate], factor: float) -> tuple[Candidate, str]:
    """The study budget by the rule, and why."""
    timed = [c for c in cands if premise_minutes(c, factor) is not None]
    in_time = [c for c in timed if premise_minutes(c, factor) <= PREMISE_MINUTES]
    admissible = [c for c in in_time if c.converged()]
    if admissible:
        best = min(
            admissible,
            key=lambda c: (round(abs(c.mean("drop") - PAPER_DROP), 6), premise_minutes(c, factor)),
        )
        return best, "the admissible candidate whose drop is closest to the paper's 37.81"
    if not in_time:
        raise ValueError("no study-budget candidate fits the premise study's time cap")
    best = min(in_time, key=lambda c: c.mean("oracle") - c.mean("fedavg_iid"))
    return best, "none admissible: within the time cap, FedAvg IID closest to the Oracle"


def choose_sweep(
    cands: Sequence[Candidate], study: Candidate, timed: dict, factor: float, seeds: int
) -> tuple[Candidate, str]:
    """The sweep budget by the rule (its tables over ``seeds`` seeds), and why."""
    focus = focus_minutes(study, factor, seeds_for(study, factor))
    minutes = {
        c.name: DATA_STAGES_MINUTES + focus + tables_minutes(c, timed, factor, seeds) for c in cands
    }
    fits = [c for c in cands if minutes[c.name] <= REPRO_MINUTES]
    if not fits:
        best = min(cands, key=lambda c: (minutes[c.name], -c.mean("fedavg_iid")))
        return best, "none fits the hour: the candidate whose default `dvc repro` is shortest"
    best = max(fits, key=lambda c: c.mean("fedavg_iid"))
    return best, "the highest FedAvg IID whose default `dvc repro` fits the hour"


def study_seeds(record: dict) -> dict:
    """The premise study's seeds at the chosen study budget: as many as its time cap allows,
    and at least :data:`STUDY_SEEDS`."""
    name = record["study"]["name"]
    c = next(Candidate.from_record(d) for d in record["candidates"] if d["name"] == name)
    per_seed = premise_minutes(c, record["intel_per_here"], seeds=1)
    return {
        "per_seed": per_seed,
        "allowed": int(PREMISE_MINUTES // per_seed),
        "fewest": STUDY_SEEDS,
        "seeds": seeds_for(c, record["intel_per_here"]),
    }


def repro_minutes(study: Candidate, sweep: Candidate, timed: dict, factor: float, seeds: int):
    """The default `dvc repro` with these two budgets; None where ``study`` has no timed FOGL
    cell (a candidate screened for its baselines alone)."""
    focus = focus_minutes(study, factor, seeds_for(study, factor))
    if focus is None:
        return None
    return DATA_STAGES_MINUTES + focus + tables_minutes(sweep, timed, factor, seeds)


def _iv(values) -> str:
    iv = mean_ci(values)
    return f"{iv.mean:.1f}" + ("" if iv.n < 2 else f" ± {iv.half_width:.1f}")


def render(record: dict) -> list[str]:
    """The candidates table and the two choices, from ``reports/budget_candidates.json``."""
    cands = [Candidate.from_record(d) for d in record["candidates"]]
    factor, timed, seeds = record["intel_per_here"], record["timed_sweep"], record["sweep_seeds"]
    study = next(c for c in cands if c.name == record["study"]["name"])
    sweep = next(c for c in cands if c.name == record["sweep"]["name"])
    lines = [
        "## How the two budgets were chosen",
        "",
        f"Every candidate tried, on this draw (`{record['command']}`; times measured on "
        f"{record['machine']} and carried to the two-core Intel machine x {factor:.2f}, "
        f"{record['factor_source']}). Oracle and FedAvg (%), mean over the seeds ± 95% "
        "interval; *drop*: FedAvg IID minus FedAvg r = 1.0, paired by seed; *premise*: the "
        f"premise study over {STUDY_SEEDS} seeds, estimated from the candidate's timed cells "
        "(FedAvg, FOGL-FedAvg at r = 1.0, time only, and the Oracle); *`dvc repro`*: the default "
        "pipeline with the candidate in its role and the other budget as chosen (the tables "
        f"scaled from `{timed['source']}`, timed at {timed['candidate']}, by the ratio of the "
        "FedAvg cells). Only baseline figures (Oracle, "
        "FedAvg, and the local Ensemble of the chosen one below) chose; no FOGL accuracy was "
        "read. The choice was fixed in "
        f"commit {record.get('fixed_in') or '(the commit that adds this record)'}.",
        "",
        "| role | candidate | generator | seeds | Oracle | FedAvg IID | FedAvg r = 1.0 | drop | "
        "premise (min) | `dvc repro` (min) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cands:
        prem = premise_minutes(c, factor)
        if c.role == "study":
            repro = repro_minutes(c, sweep, timed, factor, seeds)
        else:
            repro = repro_minutes(study, c, timed, factor, seeds)
        mark = " **(chosen)**" if c in (study, sweep) else ""
        loaded = "" if c.seconds.get("timed_alone") else " *"
        lines.append(
            f"| {c.role} | {c.name}{mark} | {c.generator} | {len(c.seeds)} | {_iv(c.oracle)} | "
            f"{_iv(c.fedavg_iid)} | {_iv(c.fedavg_r1)} | {_iv(c.drop)} | "
            f"{'-' if prem is None else f'{prem:.0f}{loaded}'} | "
            f"{'-' if repro is None else f'{repro:.0f}{loaded}'} |"
        )
    lines += [
        "",
        "\\*: the candidate's cells were timed while other work ran on the machine (the "
        "estimate is high); the others were timed with nothing else running.",
        "",
        f"**The study budget: {study.name}** ({record['study']['why']}; admissible: the premise "
        f"study at most {PREMISE_MINUTES:.0f} min, FedAvg IID at least the Oracle minus "
        f"{CONVERGED_WITHIN:.0f} points). **The sweep budget: {sweep.name}** "
        f"({record['sweep']['why']}, {seeds} seed(s): at most {REPRO_MINUTES:.0f} min).",
    ]
    return lines
