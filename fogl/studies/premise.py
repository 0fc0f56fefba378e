"""The premise study: does category skew hurt plain federated averaging, and does FOGL on top of
it recover more the stronger the skew? The paper's central claim (Table II: FedAvg 92.16 ->
54.35 % from IID to r = 1.0; FOGL-Avg minus FedAvg -0.05 ... +11.94 points), asked on the
tables' benchmark at the study budget, over its seeds.

Per seed: FedAvg and FOGL-FedAvg at every r of Table II (no server data), the Oracle, and the two
A/A replicas (FedAvg at IID and r = 1.0, only the robots' training stream redrawn). The cells are
the table cells' own (:func:`fogl.experiments.run_cell`), judged (each FOGL elimination's two
models scored on the test set, a diagnosis the method never reads), kept in the cell cache and
logged to MLflow as the tables' are.

**Pre-registered**: this module's claims, statistics and thresholds were committed before the
study's first run, in the commit that added this file (the report names it, and any later commit
that changed the file). The family, Holm-adjusted over its three rows, each statistic computed
per seed and so paired:

* F1: FOGL-Avg minus FedAvg at r = 1.0 > 0 (paper +11.94);
* F2: the least-squares slope over r = 0 ... 1.0 of FOGL-Avg minus FedAvg > 0 (paper +12.5 points
  per unit r);
* F3: FOGL-Avg minus FedAvg at IID within ±2 points (equivalence, TOST; paper -0.05).

Outside the family, each as it comes out: P1, the premise (FedAvg IID minus r = 1.0 > 0, paper
37.81); P2, FedAvg's slope over r < 0 (paper -42.13); and the A/A checks (true difference 0,
expected inconclusive). Verdicts: the 95% interval's (a one-sided t-test at 0.025 each way), and
Holm's over the family at 0.05. Beside each row, the smallest effect its n seeds detect with 80 %
power at the A/A spread (the pooled sd of the study's own A/A differences, carried through the
statistic: a difference of two cells has the A/A sd, a slope over the five columns that sd times
the norm of the least-squares weights), and for F3 the smallest margin its seeds confirm with 80
% power at a true 0.

The mechanism, per r (whatever it comes out as): clusters, their ARI against the robots'
categories and home/office, robots eliminated (Step 2) and per Step-1 round, the share of
eliminations whose replacement's model scores lower on the test set, Step 1's length and whether
the rule or the cap ended it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..experiments.paper import AA_CELLS, AA_ROW, RATIOS
from ..experiments.settings import Settings
from ..experiments.spec import CellResult, CellSpec
from ..method.fogl import cluster_agreement
from ..reporting.claims import AA_CHECKS, COLUMNS, Claim, check_claims, slope_over_r
from ..reporting.intervals import (
    ALPHA,
    Above,
    Below,
    Interval,
    Within,
    detectable_effect,
    detectable_margin,
    mean_ci,
)
from ..reporting.tables import load_paper
from .common import write_files

COMMAND = "dvc repro studies/dvc.yaml:premise"
EQUIVALENCE_MARGIN = 2.0  # F3: FOGL-Avg within this many points of FedAvg at IID
TABLE = 2  # the value keys are Table II's: (2, row, column)
BASE, FOGL = "FedAvg", "FOGL-Avg"


def _v(v, row: str, col: str):
    return v[(TABLE, row, col)]


def gain(v, col: str):
    """FOGL-Avg minus FedAvg in one column (points)."""
    return _v(v, FOGL, col) - _v(v, BASE, col)


def gain_slope(v):
    """The least-squares slope over r of FOGL-Avg minus FedAvg (points per unit r)."""
    return slope_over_r([gain(v, c) for c in COLUMNS])


def skew_drop(v):
    return _v(v, BASE, "IID") - _v(v, BASE, "r=1.0")


def fedavg_slope(v):
    return slope_over_r([_v(v, BASE, c) for c in COLUMNS])


FAMILY: tuple[Claim, ...] = (
    Claim(
        "F1",
        "FOGL-Avg improves on FedAvg at r = 1.0, each robot holding one category (Table II: "
        "66.29 vs 54.35, +11.94)",
        "FOGL-Avg minus FedAvg at r = 1.0, paired by seed (points)",
        Above(0.0),
        lambda v: gain(v, "r=1.0"),
        quoted=11.94,
    ),
    Claim(
        "F2",
        "the more category-skewed the robots' data, the larger FOGL's improvement (Table II: "
        "-0.05, +0.62, +4.41, +7.98, +11.94 at r = 0 ... 1.0)",
        "least-squares slope over r = 0, 0.25, 0.5, 0.75, 1 of FOGL-Avg minus FedAvg (points "
        "per unit r)",
        Above(0.0),
        gain_slope,
    ),
    Claim(
        "F3",
        "FOGL costs nothing when the data are IID (Table II: FOGL-Avg minus FedAvg -0.05)",
        "FOGL-Avg minus FedAvg at IID, paired by seed (points)",
        Within(EQUIVALENCE_MARGIN),
        lambda v: gain(v, "IID"),
    ),
)
PREMISE: tuple[Claim, ...] = (
    Claim(
        "P1",
        "category skew costs FedAvg accuracy (Table II: 92.16 at IID, 54.35 at r = 1.0)",
        "FedAvg IID minus FedAvg r = 1.0, paired by seed (points)",
        Above(0.0),
        skew_drop,
        quoted=37.81,
        in_family=False,
    ),
    Claim(
        "P2",
        "FedAvg falls as r grows (Table II: 92.16, 84.67, 69.12, 54.96, 54.35)",
        "least-squares slope of FedAvg over r = 0 ... 1.0 (points per unit r)",
        Below(0.0),
        fedavg_slope,
        in_family=False,
    ),
)
CLAIMS = FAMILY + PREMISE + AA_CHECKS
# a slope over the five columns of independent per-cell noise: sd times the weights' norm
SLOPE_FACTOR = float(np.linalg.norm([slope_over_r(np.eye(5)[k]) for k in range(5)]))
SCALED = {"F2": SLOPE_FACTOR, "P2": SLOPE_FACTOR}


def seed_cells(seed: int) -> list[CellSpec]:
    """One seed's cells: FedAvg and FOGL-FedAvg at every r, the Oracle and the A/A replicas."""
    cells = [CellSpec("fedavg", r, seed=seed) for r, _ in RATIOS]
    cells += [CellSpec("fedavg", r, "fogl", seed=seed) for r, _ in RATIOS]
    cells.append(CellSpec("oracle", 0.0, seed=seed))
    return cells + [replace(spec, seed=seed) for spec in AA_CELLS.values()]


def study_cells(seeds: Sequence[int]) -> list[CellSpec]:
    return [c for s in seeds for c in seed_cells(s)]


def _key(spec: CellSpec) -> tuple[int, str, str]:
    col = dict(RATIOS)[float(spec.r)]
    if spec.replica:
        return (TABLE, AA_ROW, col)
    if spec.method == "oracle":
        return (TABLE, "Oracle", "IID")
    return (TABLE, FOGL if spec.variant == "fogl" else BASE, col)


def seed_values(results: Sequence[CellResult]) -> tuple[dict, dict]:
    """Per seed, its values keyed as Table II's (``(2, row, column)``), and the keys whose run
    did not train (a claim reading one leaves that seed out, and says so)."""
    values: dict[int, dict] = {}
    untrained: dict[int, set] = {}
    for res in results:
        key = _key(res.spec)
        values.setdefault(res.spec.seed, {})[key] = res.accuracy
        if not res.trained:
            untrained.setdefault(res.spec.seed, set()).add(key)
    return values, untrained


def aa_sd(rows: Sequence[dict]) -> float:
    """The pooled sd of the A/A differences (the root of their mean variance)."""
    sds = [r["ours_sd"] for r in rows if r["aa_check"] and r["ours_sd"] is not None]
    return math.sqrt(sum(s * s for s in sds) / len(sds)) if sds else math.nan


def evaluate(results: Sequence[CellResult]) -> dict:
    """Every claim's row (:func:`fogl.reporting.claims.check_claims` on the study's values, Holm
    over the family), each with the smallest effect detected at 80 % power at the A/A spread."""
    values, untrained = seed_values(results)
    rows = check_claims(load_paper(), values, untrained, CLAIMS)
    sd = aa_sd(rows)
    m = sum(r["family"] for r in rows)
    for r in rows:
        s = sd * SCALED.get(r["id"], 1.0)
        n = r["n_seeds"]
        detect = detectable_margin if r["id"] == "F3" else detectable_effect
        r["detectable_80"] = _finite(detect(s, n))
        r["detectable_80_holm"] = _finite(detect(s, n, ALPHA / m)) if r["family"] else None
    return {"claims": rows, "aa_sd": _finite(sd), "family_size": m}


def _finite(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


# ---------------------------------------------------------------- the mechanism


def cell_mechanism(res: CellResult) -> dict:
    """What one judged FOGL cell's record says Step 1 and Step 2 did."""
    f = res.fogl
    gains = [g for s in f["step1"] for g in s.get("replacement_gain", [])]
    return {
        "seed": res.spec.seed,
        "clusters": len(f["clusters"]),
        **cluster_agreement(f["clusters"], f["dominant_categories"]),
        "eliminated": len(f["eliminated"]),
        "eliminated_per_round": [len(s["eliminated"]) for s in f["step1"]],
        "replacement_gain": gains,
        "step1_rounds": f["step1_rounds"],
        "by_rule": bool(f["step1_by_rule"]),
    }


def mechanism(results: Sequence[CellResult]) -> dict[str, dict]:
    """Per column: the FOGL cells' mechanism per seed and summarised."""
    out = {}
    for r, col in RATIOS:
        cells = [cell_mechanism(x) for x in results if x.spec.variant == "fogl" and x.spec.r == r]
        gains = [g for c in cells for g in c["replacement_gain"]]

        def iv(key, cells=cells):
            return _iv(mean_ci(c[key] for c in cells))

        out[col] = {
            "per_seed": cells,
            "clusters": iv("clusters"),
            "ari_category": iv("ari_category"),
            "ari_home_office": iv("ari_home_office"),
            "eliminated": iv("eliminated"),
            "eliminated_per_round": _iv(
                mean_ci(float(np.mean(c["eliminated_per_round"])) for c in cells)
            ),
            "eliminations_judged": len(gains),
            "replacements_worse": _iv(mean_ci(100.0 * (g < 0) for g in gains)),
            "step1_rounds": [c["step1_rounds"] for c in cells],
            "by_rule": sum(c["by_rule"] for c in cells),
            "runs": len(cells),
        }
    return out


def _iv(i: Interval) -> dict:
    return {"mean": _finite(i.mean), "half_width": _finite(i.half_width), "n": i.n}


def _ivt(d: Mapping) -> str:
    mean = math.nan if d["mean"] is None else d["mean"]
    hw = math.nan if d["half_width"] is None else d["half_width"]
    return Interval(mean, hw, d["n"]).text()


# ---------------------------------------------------------------- the curves and the report


def curves(results: Sequence[CellResult]) -> dict:
    """Accuracy over r per method (mean and 95% half-width over the seeds), and the Oracle."""
    out = {}
    for name, variant in ((BASE, "none"), (FOGL, "fogl")):
        rows = []
        for r, _ in RATIOS:
            acc = [
                x.accuracy
                for x in results
                if x.spec.method == "fedavg"
                and x.spec.variant == variant
                and x.spec.r == r
                and x.spec.replica == 0
            ]
            rows.append(_iv(mean_ci(acc)))
        out[name] = rows
    out["Oracle"] = _iv(mean_ci(x.accuracy for x in results if x.spec.method == "oracle"))
    return out


def paper_curves() -> dict[str, list[float]]:
    paper = load_paper()
    return {row: [paper[(TABLE, row, c)] for c in COLUMNS] for row in (BASE, FOGL)}


def _num(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _claim_row(c: dict) -> str:
    mean = math.nan if c["ours_mean"] is None else c["ours_mean"]
    hw = math.nan if c["ours_ci95"] is None else c["ours_ci95"]
    holm = c["holm_verdict"] if c["family"] else "-"
    detect = _num(c["detectable_80"])
    if c["family"]:
        detect += f" / {_num(c['detectable_80_holm'])}"
    left = f" ({', '.join(c['left_out'])} left out)" if c["left_out"] else ""
    return (
        f"| {c['id']} | {c['claim']} | {c['statistic']} | {c['rule']} | {_num(c['paper'])} | "
        f"{Interval(mean, hw, c['n_seeds']).text()} | {c['n_seeds']}{left} | {c['verdict']} | "
        f"{holm} | {detect} |"
    )


def report(
    results: Sequence[CellResult],
    settings: Settings,
    minutes: float,
    machine: str,
    markdown: Path,
    json_path: Path,
    figure: Path,
    preregistered: dict | None = None,
) -> str:
    """reports/premise.md, its JSON and its figure; returns the Markdown. ``preregistered``:
    the commit that added this module (``commit``) and the later ones that changed it
    (``changed_since``), where git knows them."""
    from ..reporting.figures import premise_figure

    seeds = sorted({x.spec.seed for x in results})
    ev = evaluate(results)
    mech = mechanism(results)
    lines_ = curves(results)
    premise_figure(lines_, paper_curves(), [r for r, _ in RATIOS], figure, settings.budget_now)
    rows = ev["claims"]
    head = (
        "| # | claim | statistic (per seed) | holds if | paper | ours (mean ± 95% CI) | n | "
        "verdict (95%) | Holm verdict | detected at 80 % power: per claim / Holm (points) |"
    )
    sep = "|---|---|---|---|---|---|---|---|---|---|"
    f = settings.fogl
    reg = preregistered or {}
    pre = f"commit {reg['commit']}" if reg.get("commit") else "the commit that added it"
    since = reg.get("changed_since") or []
    changed = (
        f" Changed since by {', '.join(since)} (`git log -- fogl/studies/premise.py`)."
        if since
        else " Unchanged since."
    )
    text_lines = [
        "# The premise study: category skew, FedAvg and FOGL",
        "",
        f"Command: `{COMMAND}` ({len(results)} cells, seeds {seeds}; {minutes:.0f} min on "
        f"{machine}).",
        "",
        "On the tables' benchmark (`data/prepared/study/`) at the study budget "
        f"({settings.budget_now.text()}), no data on the server: per seed FedAvg and FOGL-FedAvg "
        "at every r, the Oracle, and the two A/A replicas; every difference paired within a "
        "seed (the same partition, start model and test images). FOGL at params.yaml's "
        f"settings: beta = {f.beta:g}, gamma = {f.gamma}, Step-1 cap {f.step1_max_rounds} of "
        f"{settings.rounds} rounds, {f.views} views. The claims, their statistics and thresholds "
        f"were pre-registered in {pre} (`fogl/studies/premise.py`, `docs/results.md`), before "
        f"the study's first run.{changed if reg else ''}",
        "",
        "![accuracy over r](figures/premise.png)",
        "",
        "## The pre-registered family (Holm over F1-F3)",
        "",
        "A verdict *holds* or is *contradicted* when the 95% interval lies wholly on one side of "
        "the threshold (for F3, wholly inside or outside ±2 points); otherwise *inconclusive*. "
        f"Holm's verdict adjusts over the family's m = {ev['family_size']} claims at 0.05. The "
        "last column: the smallest true effect the n seeds detect with 80 % power at the A/A "
        f"spread (pooled A/A sd {_num(ev['aa_sd'])} points; a slope's spread that sd x "
        f"{SLOPE_FACTOR:.2f}), for F3 the smallest margin they confirm at a true 0.",
        "",
        head,
        sep,
        *[_claim_row(c) for c in rows if c["family"]],
        "",
        "## The premise and the A/A checks (outside the family)",
        "",
        head,
        sep,
        *[_claim_row(c) for c in rows if not c["family"]],
        "",
        "The A/A rows run FedAvg twice with only the robots' training stream redrawn: their true "
        "difference is 0, so *inconclusive* is what they should read.",
        "",
        "## Accuracy over r",
        "",
        "| cell | " + " | ".join(COLUMNS) + " |",
        "|---|" + "---|" * len(COLUMNS),
    ]
    paper = load_paper()
    for name in (BASE, FOGL):
        text_lines.append(f"| {name}, ours | " + " | ".join(_ivt(d) for d in lines_[name]) + " |")
        text_lines.append(
            f"| {name}, paper | "
            + " | ".join(f"{paper[(TABLE, name, c)]:.2f}" for c in COLUMNS)
            + " |"
        )
    text_lines += [
        f"| Oracle, ours | {_ivt(lines_['Oracle'])} |" + " |" * (len(COLUMNS) - 1),
        f"| Oracle, paper | {paper[(TABLE, 'Oracle', 'IID')]:.2f} |" + " |" * (len(COLUMNS) - 1),
        "",
        "## The mechanism, per r",
        "",
        "What FOGL's Step 1 and Step 2 did in each FOGL-FedAvg cell above, whatever it came out "
        "as. ARI: adjusted Rand index of the Step-2 clusters against the robots' categories and "
        "their home/office group (each robot has a category of its own, so the category ARI is 0 "
        "whenever two robots share a cluster); *eliminated*: the robots Step 2 leaves out (of "
        f"{settings.partition.n_robots}); *per round*: eq. (2)'s eliminations in a Step-1 round, "
        "averaged over the rounds; *replacements worse*: the share of all eliminations (every "
        "round and seed) whose replacement's local model scores lower on the test set than the "
        "eliminated robot's; *Step 1*: its length per seed, and the runs the stopping rule "
        f"ended (the others the cap of {f.step1_max_rounds}).",
        "",
        "| r | clusters | ARI category | ARI home/office | eliminated | eliminated per round | "
        "eliminations judged | replacements worse (%) | Step-1 lengths | by rule |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for col, m in mech.items():
        text_lines.append(
            f"| {col} | {_ivt(m['clusters'])} | {_ivt(m['ari_category'])} | "
            f"{_ivt(m['ari_home_office'])} | {_ivt(m['eliminated'])} | "
            f"{_ivt(m['eliminated_per_round'])} | {m['eliminations_judged']} | "
            f"{_ivt(m['replacements_worse'])} | "
            f"{' '.join(map(str, m['step1_rounds']))} | {m['by_rule']}/{m['runs']} |"
        )
    family = [c for c in rows if c["family"]]
    text_lines += [
        "",
        "premise: "
        + "; ".join(f"{c['id']} {c['holm_verdict']} (Holm)" for c in family)
        + "; "
        + "; ".join(f"{c['id']} {c['verdict']}" for c in rows if not c["family"]),
    ]
    text = "\n".join(text_lines) + "\n"
    record = {
        "command": COMMAND,
        "preregistered": reg,
        "seeds": seeds,
        "minutes": minutes,
        "budget": {
            "rounds": settings.rounds,
            "local_epochs": settings.train.epochs,
            "size_px": settings.model.image_size,
            "lr_decay": settings.train.lr_decay,
        },
        "equivalence_margin": EQUIVALENCE_MARGIN,
        **ev,
        "curves": lines_,
        "mechanism": mech,
        "cells": {x.spec.run_label: x.accuracy for x in results},
    }
    write_files(markdown, json_path, text, record)
    return text
