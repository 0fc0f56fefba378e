"""The paper's qualitative claims (Section V), each a statistic of a set of table values.

A claim's function runs on the paper's numbers (so the checks are known to reproduce the paper's
statements) and on each seed's tables of ours; our statistic is the mean over the seeds with its
95% interval, every difference in it paired within a seed. The verdict: *holds* (the interval
lies on the paper's side of the claim's threshold), *contradicted* (on the other side) or
*inconclusive*. The A/A check is a statistic that is zero in exact arithmetic (FedNova is FedAvg
with equal shards and equal local steps): it must come out inconclusive, or the intervals are
wrong.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .intervals import INCONCLUSIVE, Above, Interval, Within, mean_ci

# values: (table number, row, column) -> accuracy in percent, or None for "-"
Values = dict[tuple[int, str, str], float | None]
COLUMNS = ("IID", "r=0.25", "r=0.5", "r=0.75", "r=1.0")
NON_IID = COLUMNS[1:]
BASES = (
    ("Avg", "FedAvg"),
    ("Prox", "FedProx"),
    ("Nova", "FedNova"),
    ("Distill", "FedDistill"),
    ("Dfusion", "FedDfusion"),
)


def _get(v: Values, t: int, row: str, col: str) -> float | None:
    return v.get((t, row, col))


def _mean(xs) -> float:
    xs = [x for x in xs if x is not None]
    return float(np.mean(xs)) if xs else float("nan")


def _gains(v: Values, table: int, columns, suffix: str = "", bases=BASES) -> list[float]:
    out = []
    for short, base in bases:
        for c in columns:
            a, b = _get(v, table, f"FOGL-{short}{suffix}", c), _get(v, table, base, c)
            if a is not None and b is not None:
                out.append(a - b)
    return out


def accuracy_falls_with_r(v: Values) -> tuple[str, float]:
    rows = ("Ensemble", "FedAvg", "FedProx", "FedNova", "FOGL-Avg", "FOGL-Prox", "FOGL-Nova")
    drops = [
        _get(v, 2, row, "IID") - _get(v, 2, row, "r=1.0")
        for row in rows
        if _get(v, 2, row, "IID") is not None and _get(v, 2, row, "r=1.0") is not None
    ]
    return (
        "Table II: accuracy falls from IID to r = 1.0 for every algorithm (smallest drop, points)",
        min(drops, default=float("nan")),
    )


def fogl_wins_non_iid(v: Values) -> tuple[str, float]:
    g = _gains(v, 2, NON_IID, bases=BASES[:3])
    return (
        "Table II: FOGL beats its base algorithm in most non-IID cells (% of cells)",
        100.0 * float(np.mean([x > 0 for x in g])) if g else float("nan"),
    )


def gain_grows_with_r(v: Values) -> tuple[str, float]:
    low = _mean(_gains(v, 2, ("r=0.25",), bases=BASES[:3]))
    high = _mean(_gains(v, 2, ("r=1.0",), bases=BASES[:3]))
    return (
        "Table II: FOGL's gain grows with heterogeneity (gain at r = 1.0 minus gain at r = 0.25, "
        "points)",
        high - low,
    )


def max_gain_r1(v: Values) -> tuple[str, float]:
    return "Table II: largest FOGL gain at r = 1.0 (points; paper: 13.22 for FOGL-Prox)", max(
        _gains(v, 2, ("r=1.0",), bases=BASES[:3]), default=float("nan")
    )


def table3_mean_gain(v: Values) -> tuple[str, float]:
    return "Table III: FOGL's mean gain over its base algorithm (points; paper: 4.7)", _mean(
        _gains(v, 3, COLUMNS)
    )


def kd_beats_average(v: Values) -> tuple[str, float]:
    kd = _mean(_get(v, 3, r, c) for r in ("FedDistill", "FedDfusion") for c in COLUMNS)
    avg = _mean(_get(v, 3, r, c) for r in ("FedAvg", "FedProx", "FedNova") for c in COLUMNS)
    return (
        "Table III: KD baselines beat average-based ones (mean difference, points; paper: 4.32)",
        kd - avg,
    )


def light_close_to_full(v: Values) -> tuple[str, float]:
    pairs = [
        (_get(v, 3, f"FOGL-{s}", c), _get(v, 3, f"FOGL-{s}-l", c))
        for s, _ in BASES
        for c in COLUMNS
    ]
    return "Table III: FOGL-l is close to FOGL (mean drop of FOGL-l, points; paper: 0.90)", _mean(
        a - b for a, b in pairs if a is not None and b is not None
    )


def kd_hurt_by_jacquard(v: Values) -> tuple[str, float]:
    rows = ("FedDistill", "FedDfusion")
    drop = _mean(_get(v, 3, r, c) for r in rows for c in COLUMNS) - _mean(
        _get(v, 4, r, c) for r in rows for c in COLUMNS
    )
    return (
        "Table IV vs III: the Jacquard set on the server lowers the KD baselines (mean drop, "
        "points)",
        drop,
    )


def average_fogl_beats_kd_fogl_jacquard(v: Values) -> tuple[str, float]:
    avg = _mean(_get(v, 4, f"FOGL-{s}", c) for s in ("Avg", "Prox", "Nova") for c in COLUMNS)
    kd = _mean(_get(v, 4, f"FOGL-{s}", c) for s in ("Distill", "Dfusion") for c in COLUMNS)
    return (
        "Table IV: average-based FOGL beats KD-based FOGL with Jacquard on the server (points; "
        "paper: 8.2)",
        avg - kd,
    )


def cornell_pretraining_best(v: Values) -> tuple[str, float]:
    rows = ("FedAvg", "FedNova", "FOGL-Avg", "FOGL-Nova")
    cornell = _mean(_get(v, 5, r, f"cornell/{c}") for r in rows for c in ("IID", "r=1.0"))
    scratch = _mean(_get(v, 5, r, f"scratch/{c}") for r in rows for c in ("IID", "r=1.0"))
    return (
        "Table V: Cornell pretraining beats training from scratch (mean gain, points)",
        cornell - scratch,
    )


def jacquard_pretraining_worse(v: Values) -> tuple[str, float]:
    rows = [
        r
        for r in (
            "FedAvg",
            "FedNova",
            "FedDfusion",
            "FOGL-Avg-l",
            "FOGL-Nova-l",
            "FOGL-Dfusion-l",
            "FOGL-Avg",
            "FOGL-Nova",
            "FOGL-Dfusion",
        )
    ]
    cornell = _mean(_get(v, 5, r, f"cornell/{c}") for r in rows for c in ("IID", "r=1.0"))
    jacquard = _mean(_get(v, 5, r, f"jacquard/{c}") for r in rows for c in ("IID", "r=1.0"))
    return (
        "Table V: Jacquard pretraining is worse than Cornell pretraining (mean gap, points)",
        cornell - jacquard,
    )


def fogl_best_per_backbone(v: Values) -> tuple[str, float]:
    gaps = []
    for b in ("alexnet", "resnet50", "grconvnet"):
        fogl = _mean(
            _get(v, 6, f"FOGL-{s}", f"{b}/{c}")
            for s in ("Avg", "Nova", "Dfusion")
            for c in ("IID", "r=1.0")
        )
        base = _mean(
            _get(v, 6, r, f"{b}/{c}")
            for r in ("FedAvg", "FedNova", "FedDfusion")
            for c in ("IID", "r=1.0")
        )
        gaps.append(fogl - base)
    return (
        "Table VI: FOGL beats the baselines on average for every backbone (smallest mean gain, "
        "points)",
        min(gaps),
    )


def aa_fednova_fedavg_iid(v: Values) -> tuple[str, float]:
    a, b = _get(v, 2, "FedNova", "IID"), _get(v, 2, "FedAvg", "IID")
    return (
        "A/A check, Table II: FedNova minus FedAvg at IID, the same run in exact arithmetic "
        "(points; must be inconclusive)",
        float("nan") if a is None or b is None else a - b,
    )


CLAIMS: tuple[Callable[[Values], tuple[str, float]], ...] = (
    accuracy_falls_with_r,
    fogl_wins_non_iid,
    gain_grows_with_r,
    max_gain_r1,
    table3_mean_gain,
    kd_beats_average,
    light_close_to_full,
    kd_hurt_by_jacquard,
    average_fogl_beats_kd_fogl_jacquard,
    cornell_pretraining_best,
    jacquard_pretraining_worse,
    fogl_best_per_backbone,
)
AA_CHECKS = (aa_fednova_fedavg_iid,)
# What "holds" means for each statistic: positive (most), above 50% (the share of wins), or
# small (FOGL-l's drop within 2 points).
_RULES = {fogl_wins_non_iid: Above(50.0), light_close_to_full: Within(2.0)}


def check_claims(paper: Values, ours: dict[int, Values]) -> list[dict]:
    """Every claim (and the A/A check) on the paper's values and on ours (seed -> that seed's
    values): the paper's figure, our per-seed figures, their mean and 95% interval, the
    verdict."""
    out = []
    for claim in CLAIMS + AA_CHECKS:
        rule = _RULES.get(claim, Above(0.0))
        text, p = claim(paper)
        per_seed = {seed: claim(values)[1] for seed, values in sorted(ours.items())}
        iv = mean_ci(per_seed.values())
        verdict = rule.verdict(iv)
        aa = claim in AA_CHECKS
        out.append(
            {
                "claim": text,
                "rule": rule.describe(),
                "paper": None if np.isnan(p) else p,
                "holds_in_paper": None if np.isnan(p) else bool(rule.holds_at(p)),
                "ours_per_seed": {str(k): v for k, v in per_seed.items()},
                "ours_mean": iv.mean,
                "ours_ci95": iv.half_width,
                "n_seeds": iv.n,
                "verdict": verdict,
                "aa_check": aa,
                "aa_passed": (verdict == INCONCLUSIVE) if aa else None,
            }
        )
    return out


def render_claims(claims: list[dict]) -> list[str]:
    """Markdown lines: one table row per claim."""
    lines = [
        "| claim | holds if | paper | ours (mean ± 95% CI) | seeds | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for c in claims:
        paper = "-" if c["paper"] is None else f"{c['paper']:.2f}"
        ours = Interval(c["ours_mean"], c["ours_ci95"], c["n_seeds"]).text()
        verdict = c["verdict"]
        if c["aa_check"]:
            verdict += " (A/A: as it must)" if c["aa_passed"] else " (A/A FAILED: intervals wrong)"
        lines.append(
            f"| {c['claim']} | {c['rule']} | {paper} | {ours} | {c['n_seeds']} | {verdict} |"
        )
    return lines
