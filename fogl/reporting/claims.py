"""The paper's qualitative claims (Section V), each a pre-specified statistic of a set of table
values, tested against our tables seed by seed.

A claim states what the paper says (``text``, with its figure where the text quotes one) and the
one statistic that tests it (``statistic``, with its units): always a fixed contrast - a mean of
paired differences, a least-squares slope over r, a share of cells - never the largest or the
smallest of several (a maximum of noisy gains "holds" by chance more often the more seeds there
are; a minimum is biased the other way). The statistic runs on the paper's numbers, so each
check is known to reproduce the paper's own figures, and on each seed's tables of ours: every
difference in it is paired within a seed (the same partition, start model and test images).

Per claim: the per-seed values, the seeds left out and why (a seed is left out when a table
entry the claim reads did not train in that seed - its final model no better than its start
model - or has no value), ``n`` the seeds used, their mean with its 95% interval, the one-sided
p-values of "holds" and "contradicted" (:mod:`.intervals`), the verdict at 95% and the
Holm-adjusted verdict over the family of every claim (family-wise level 5%), and the smallest
distance from the threshold that the measured spread and ``n`` could settle, per claim and at
Holm's strictest step.

The A/A checks are outside the family: FedAvg twice, at IID and at r = 1.0, with the same
partition and start model and only the robots' training stream redrawn (``AA_ROW`` in Table II),
so their true difference is 0; they are reported as they come out and are expected to be
inconclusive (a decisive one is a 5% event, or a sign that the intervals are too narrow).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..experiments.paper import AA_CELLS, AA_ROW, TABLES, cell_for
from .intervals import (
    ALPHA,
    CONTRADICTED,
    HOLDS,
    INCONCLUSIVE,
    NO_SPREAD,
    Above,
    Below,
    Interval,
    Rule,
    Sample,
    Within,
    decide,
    holm,
    min_effect,
    t_critical,
    two_sided,
    verdict_text,
)

Key = tuple[int, str, str]  # (table number, row, column)
# values: key -> accuracy in percent, or None for "-" (or arrays of simulated draws)
Values = Mapping[Key, float | None]
COLUMNS = ("IID", "r=0.25", "r=0.5", "r=0.75", "r=1.0")
R = np.array([0.0, 0.25, 0.5, 0.75, 1.0])  # the r of each column of COLUMNS
NON_IID = COLUMNS[1:]
MIDDLE = COLUMNS[1:4]  # r = 0.25, 0.5, 0.75
EXTREMES = ("IID", "r=1.0")
AVERAGE = (("Avg", "FedAvg"), ("Prox", "FedProx"), ("Nova", "FedNova"))
KD = (("Distill", "FedDistill"), ("Dfusion", "FedDfusion"))
BASES = AVERAGE + KD
# Tables V and VI: FedAvg, FedNova, FedDfusion and FOGL on each
ROWS_V_VI = (("Avg", "FedAvg"), ("Nova", "FedNova"), ("Dfusion", "FedDfusion"))
SCRATCH_ROWS = ("FedAvg", "FedNova", "FOGL-Avg", "FOGL-Nova")  # Table V rows with a scratch value
BACKBONES = (("alexnet", "AlexNet"), ("resnet50", "ResNet-50"), ("grconvnet", "GR-ConvNet"))
_ROMAN = {2: "II", 3: "III", 4: "IV", 5: "V", 6: "VI"}


# ----------------------------------------------------------------------------- statistics
# Each works on floats and, entry by entry, on arrays of simulated draws; a missing value reads
# as NaN, so a statistic that needs it is NaN (and its seed is left out, with the reason).


def _get(v: Values, table: int, row: str, col: str):
    x = v.get((table, row, col))
    return math.nan if x is None else x


def _mean(xs):
    return np.mean(np.stack([np.asarray(x, dtype=float) for x in xs]), axis=0)


def _cells(v: Values, table: int, rows, cols) -> list:
    return [_get(v, table, r, c) for r in rows for c in cols]


def _gains(v: Values, table: int, cols, pairs, light: bool = False, col_fmt: str = "{}") -> list:
    """FOGL-X (FOGL-X-l with ``light``) minus X, one per pair and column."""
    suffix = "-l" if light else ""
    return [
        _get(v, table, f"FOGL-{s}{suffix}", col_fmt.format(c))
        - _get(v, table, base, col_fmt.format(c))
        for s, base in pairs
        for c in cols
    ]


_W = (R - R.mean()) / np.sum((R - R.mean()) ** 2)


def slope_over_r(ys) -> float:
    """The least-squares slope of ``ys`` (one per column of COLUMNS) over r, per unit r."""
    return sum(w * y for w, y in zip(_W, ys))


def accuracy_slope(v: Values):
    rows = ("Ensemble", "FedAvg", "FedProx", "FedNova", "FOGL-Avg", "FOGL-Prox", "FOGL-Nova")
    return _mean(slope_over_r([_get(v, 2, row, c) for c in COLUMNS]) for row in rows)


def non_iid_gain(v: Values):
    """FOGL-X minus X over Table II's 12 non-IID cells (X = FedAvg, FedProx, FedNova): a mean
    gain, not the share of wins (a bounded share, 100 % in every seed, would measure no spread
    for a t-test to read)."""
    return _mean(_gains(v, 2, NON_IID, AVERAGE))


def gain_slope(v: Values):
    return _mean(slope_over_r(_gains(v, 2, COLUMNS, [pair])) for pair in AVERAGE)


def prox_gain_r1(v: Values):
    return _get(v, 2, "FOGL-Prox", "r=1.0") - _get(v, 2, "FedProx", "r=1.0")


def table3_gain(v: Values):
    return _mean(_gains(v, 3, COLUMNS, BASES))


def server_data_gain(v: Values):
    """FOGL-Avg, -Prox and -Nova with the Cornell set on the server (Table III) minus the same
    rows without it (Table II), cell by cell at r = 0.25, 0.5, 0.75: what the server set adds
    to one method. 1.15 on the paper's tables; its text's 1.7 is all five FOGL rows of Table
    III against Table II's three, which mixes in the KD-based rows Table II does not have."""
    rows = [f"FOGL-{s}" for s, _ in AVERAGE]
    return _mean(_cells(v, 3, rows, MIDDLE)) - _mean(_cells(v, 2, rows, MIDDLE))


def _kd_minus_average(v: Values, table: int, fogl: bool = False):
    """The KD rows' mean minus the average-based rows' over the 5 columns: the baselines, or
    FOGL on each (``fogl``)."""

    def rows(pairs):
        return [f"FOGL-{s}" if fogl else base for s, base in pairs]

    kd = _mean(_cells(v, table, rows(KD), COLUMNS))
    return kd - _mean(_cells(v, table, rows(AVERAGE), COLUMNS))


def kd_beats_average(v: Values):
    return _kd_minus_average(v, 3)


def kd_gap_shrinks(v: Values):
    return _kd_minus_average(v, 3) - _kd_minus_average(v, 3, fogl=True)


def light_drop(v: Values):
    pairs = [
        _get(v, 3, f"FOGL-{s}", c) - _get(v, 3, f"FOGL-{s}-l", c) for s, _ in BASES for c in COLUMNS
    ]
    return _mean(pairs)


def light_gain(v: Values):
    return _mean(_gains(v, 3, COLUMNS, BASES, light=True))


def kd_hurt_by_jacquard(v: Values):
    rows = [base for _, base in KD]
    return _mean(_cells(v, 3, rows, COLUMNS)) - _mean(_cells(v, 4, rows, COLUMNS))


def fogl_on_kd_jacquard(v: Values):
    return _mean(_gains(v, 4, COLUMNS, KD))


def average_fogl_beats_kd_fogl(v: Values):
    return -_kd_minus_average(v, 4, fogl=True)


def _drop_3_to_4(v: Values, rows) -> float:
    return _mean(_cells(v, 3, rows, COLUMNS)) - _mean(_cells(v, 4, rows, COLUMNS))


def kd_light_falls_more(v: Values):
    kd = _drop_3_to_4(v, [f"FOGL-{s}-l" for s, _ in KD])
    average = _drop_3_to_4(v, [f"FOGL-{s}-l" for s, _ in AVERAGE])
    return kd - average


def _init_gap(v: Values, a: str, b: str):
    return _mean(
        _get(v, 5, row, f"{a}/{c}") - _get(v, 5, row, f"{b}/{c}")
        for row in SCRATCH_ROWS
        for c in EXTREMES
    )


def cornell_over_scratch(v: Values):
    return _init_gap(v, "cornell", "scratch")


def scratch_over_jacquard(v: Values):
    return _init_gap(v, "scratch", "jacquard")


def _backbone_gain(backbone: str, light: bool) -> Callable[[Values], float]:
    def gain(v: Values):
        if light:
            return _mean(
                _get(v, 6, f"FOGL-{s}", f"{backbone}/{c}")
                - _get(v, 6, f"FOGL-{s}-l", f"{backbone}/{c}")
                for s, _ in ROWS_V_VI
                for c in EXTREMES
            )
        return _mean(_gains(v, 6, EXTREMES, ROWS_V_VI, col_fmt=f"{backbone}/{{}}"))

    return gain


def _replica_minus_fedavg(col: str) -> Callable[[Values], float]:
    def diff(v: Values):
        return _get(v, 2, AA_ROW, col) - _get(v, 2, "FedAvg", col)

    return diff


# ----------------------------------------------------------------------------- the claims


@dataclass(frozen=True)
class Claim:
    id: str
    text: str  # what the paper says, and where
    statistic: str  # what is computed per seed, with its units
    rule: Rule
    compute: Callable[[Values], float]
    quoted: float | None = None  # the figure the paper's text quotes for the statistic
    aa: bool = False  # an A/A check: outside the family, expected inconclusive
    in_family: bool = True  # False: reported as it comes out, outside Holm's family

    @property
    def family(self) -> bool:
        return self.in_family and not self.aa

    def __call__(self, values: Values):
        return self.compute(values)


_FIVE = "the 5 bases (Avg, Prox, Nova, Distill, Dfusion) x the 5 columns IID ... r = 1.0"
CLAIMS: tuple[Claim, ...] = (
    Claim(
        "II.falls",
        "Table II: accuracy falls as the non-IID rate r grows, for all the algorithms (V-A)",
        "least-squares slope of accuracy over r = 0, 0.25, 0.5, 0.75, 1, averaged over Ensemble, "
        "FedAvg, FedProx, FedNova, FOGL-Avg, FOGL-Prox, FOGL-Nova (points per unit r)",
        Below(0.0),
        accuracy_slope,
    ),
    Claim(
        "II.wins",
        "Table II: FOGL beats its base algorithm in most situations, except a few IID cases (V-A)",
        "FOGL-X minus X, mean over the 12 non-IID cells (FOGL-Avg, -Prox, -Nova x r = 0.25 ... "
        "1.0) (points)",
        Above(0.0),
        non_iid_gain,
    ),
    Claim(
        "II.gain_trend",
        "Table II: the more heterogeneous the data, the larger FOGL's improvement (V-A)",
        "least-squares slope over r = 0, 0.25, 0.5, 0.75, 1 of FOGL's gain over its base "
        "algorithm, averaged over FOGL-Avg, -Prox, -Nova (points per unit r)",
        Above(0.0),
        gain_slope,
    ),
    Claim(
        "II.prox_r1",
        "Table II: at r = 1.0 FOGL-Prox improves on FedProx by 13.22 points, the largest gain "
        "the paper quotes (V-A)",
        "FOGL-Prox minus FedProx at r = 1.0, the one cell the paper names (points)",
        Above(0.0),
        prox_gain_r1,
        quoted=13.22,
    ),
    Claim(
        "III.gain",
        "Table III: FOGL improves on the baselines by 4.7 points on average (V-B)",
        f"FOGL-X minus X, mean over {_FIVE} (points)",
        Above(0.0),
        table3_gain,
        quoted=4.7,
    ),
    Claim(
        "III.vs_II",
        "Table III vs II: with the Cornell set on the server FOGL improves by a further 1.7 "
        "points on Exp 1 in the non-IID cases r = 0.25, 0.5, 0.75 (V-B)",
        "FOGL-Avg, -Prox, -Nova in Table III minus the same rows in Table II, mean over "
        "r = 0.25, 0.5, 0.75 (points; 1.15 on the paper's tables, whose text's 1.7 compares "
        "Table III's five FOGL rows with Table II's three)",
        Above(0.0),
        server_data_gain,
        quoted=1.7,
    ),
    Claim(
        "III.kd_vs_avg",
        "Table III: the KD baselines beat the average-based ones by 4.32 points on average (V-B)",
        "mean of FedDistill, FedDfusion minus mean of FedAvg, FedProx, FedNova over the 5 "
        "columns (points)",
        Above(0.0),
        kd_beats_average,
        quoted=4.32,
    ),
    Claim(
        "III.gap_shrinks",
        "Table III: with FOGL the KD-versus-average gap shrinks from 4.32 to 1.25 points (V-B)",
        "the baselines' KD-minus-average gap (as above) minus the same gap between FOGL-Distill, "
        "-Dfusion and FOGL-Avg, -Prox, -Nova, 5 columns (points; the paper's 4.32 - 1.25)",
        Above(0.0),
        kd_gap_shrinks,
        quoted=round(4.32 - 1.25, 2),
    ),
    Claim(
        "III.light_close",
        "Table III: FOGL-l is only 0.90 points below FOGL on average, no significant difference "
        "(V-B)",
        f"FOGL-X minus FOGL-X-l, mean over {_FIVE} (points; close: within 2 points)",
        Within(2.0),
        light_drop,
        quoted=0.90,
    ),
    Claim(
        "III.light_gain",
        "Table III: FOGL-l improves on the baselines by 3.8 points on average (V-B)",
        f"FOGL-X-l minus X, mean over {_FIVE} (points)",
        Above(0.0),
        light_gain,
        quoted=3.8,
    ),
    Claim(
        "IV.kd_drop",
        "Table IV vs III: with the Jacquard set on the server FedDistill and FedDfusion do worse "
        "than in Exp 2 (V-C)",
        "mean of FedDistill, FedDfusion over the 5 columns, Table III minus Table IV (points)",
        Above(0.0),
        kd_hurt_by_jacquard,
    ),
    Claim(
        "IV.kd_gain",
        "Table IV: FOGL improves the KD baselines by 1.89 points with the Jacquard set on the "
        "server (V-C)",
        "FOGL-Distill minus FedDistill and FOGL-Dfusion minus FedDfusion, mean over the 5 "
        "columns (points)",
        Above(0.0),
        fogl_on_kd_jacquard,
        quoted=1.89,
    ),
    Claim(
        "IV.avg_vs_kd",
        "Table IV: average-based FOGL is 8.2 points above KD-based FOGL with the Jacquard set on "
        "the server (V-C)",
        "mean of FOGL-Avg, -Prox, -Nova minus mean of FOGL-Distill, -Dfusion over the 5 columns "
        "(points)",
        Above(0.0),
        average_fogl_beats_kd_fogl,
        quoted=8.2,
    ),
    Claim(
        "IV.light_drop",
        "Table IV vs III: from Exp 2 to Exp 3 the KD-based FOGL-l fall by 10.74 points, the "
        "average-based FOGL-l by only 2.08 (V-C)",
        "mean drop from Table III to IV of FOGL-Distill-l, -Dfusion-l minus that of FOGL-Avg-l, "
        "-Prox-l, -Nova-l, 5 columns (points; the paper's tables give 10.74 - 2.28, its text "
        "says 2.08 for the second)",
        Above(0.0),
        kd_light_falls_more,
        quoted=round(10.74 - 2.08, 2),
    ),
    Claim(
        "V.cornell",
        "Table V: the Cornell-pretrained model performs best, above training from scratch (V-D)",
        "Cornell-pretrained minus from scratch, mean over FedAvg, FedNova, FOGL-Avg, FOGL-Nova at "
        "IID and r = 1.0 (points)",
        Above(0.0),
        cornell_over_scratch,
    ),
    Claim(
        "V.jacquard",
        "Table V: a model pretrained on other-domain data (Jacquard) lowers performance: "
        "training from scratch does better (V-D)",
        "from scratch minus Jacquard-pretrained, mean over FedAvg, FedNova, FOGL-Avg, FOGL-Nova "
        "at IID and r = 1.0 (points)",
        Above(0.0),
        scratch_over_jacquard,
    ),
    *(
        Claim(
            f"VI.baselines.{b}",
            f"Table VI, {name}: FOGL shows the best accuracy on average, above the baselines (V-E)",
            "FOGL-X minus X for X = FedAvg, FedNova, FedDfusion, mean over IID and r = 1.0 "
            "(points)",
            Above(0.0),
            _backbone_gain(b, light=False),
        )
        for b, name in BACKBONES
    ),
    *(
        Claim(
            f"VI.light.{b}",
            f"Table VI, {name}: FOGL shows the best accuracy on average, above FOGL-l (V-E)",
            "FOGL-X minus FOGL-X-l for X = Avg, Nova, Dfusion, mean over IID and r = 1.0 (points)",
            Above(0.0),
            _backbone_gain(b, light=True),
        )
        for b, name in BACKBONES
    ),
)
AA_CHECKS: tuple[Claim, ...] = tuple(
    Claim(
        f"AA.{col}",
        f"A/A check, Table II {col}: FedAvg twice, the same partition and start model, only the "
        "robots' training stream redrawn (true difference 0; expected inconclusive)",
        f"FedAvg replica 1 minus FedAvg at {col} (points)",
        Above(0.0),
        _replica_minus_fedavg(col),
        aa=True,
    )
    for col in EXTREMES
)
AA_VERDICTS = {HOLDS: "above 0", CONTRADICTED: "below 0"}  # how an A/A test reads


def value_labels() -> dict[Key, str]:
    """The value keys the claims read -> the label of the cell behind each: every entry of
    Tables II-VI that the paper has, and the A/A replicas at ``(2, AA_ROW, column)``."""
    out = {}
    for table in TABLES:
        for row in table.rows:
            for column in table.columns:
                spec = cell_for(table, row, column)
                if spec is not None:
                    out[(table.number, row, column.name)] = spec.label
    for column, spec in AA_CELLS.items():
        out[(2, AA_ROW, column)] = spec.label
    return out


def key_text(key: Key) -> str:
    """``(3, "FedDfusion", "r=1.0")`` -> ``"Table III FedDfusion r=1.0"``."""
    table, row, col = key
    return f"Table {_ROMAN.get(table, table)} {row} {col}"


class _Reads(Mapping):
    """A read-only view of a seed's values that records the keys a claim reads."""

    def __init__(self, values: Values):
        self._values = values
        self.read: set[Key] = set()

    def __getitem__(self, key: Key):
        self.read.add(key)
        return self._values[key]

    def __iter__(self) -> Iterator[Key]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)


def _keys_text(keys) -> str:
    keys = sorted(keys, key=lambda k: (k[0], k[1], k[2]))
    shown = ", ".join(key_text(k) for k in keys[:3])
    return shown + (f" and {len(keys) - 3} more" if len(keys) > 3 else "")


def _per_seed(claim: Claim, values: Values, untrained: Collection[Key]) -> tuple[float, str | None]:
    """The claim's statistic on one seed's values, and why the seed is left out (None: used)."""
    reads = _Reads(values)
    x = float(claim(reads))
    failed = reads.read & set(untrained)
    if failed:
        return x, f"{_keys_text(failed)} did not train"
    missing = [k for k in reads.read if values.get(k) is None or not math.isfinite(values[k])]
    if missing:
        return x, f"{_keys_text(missing)} has no value"
    if not math.isfinite(x):
        return x, "the statistic is not a number"
    return x, None


def _finite(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def check_claims(
    paper: Values,
    ours: Mapping[int, Values],
    untrained: Mapping[int, Collection[Key]] | None = None,
    claims: Sequence[Claim] | None = None,
) -> list[dict]:
    """Every claim (``claims``, default the tables' and then the A/A checks), on the paper's
    values and on ours (``ours``: seed -> that seed's values; ``untrained``: seed -> the keys
    whose run did not train in that seed); Holm's family is the claims ``in_family`` that are
    not A/A checks.
    Each row: the statistic on the paper's values, ours per seed, the seeds left out and why,
    ``n``, mean and 95% interval, p-values, the verdict at 95%, the Holm-adjusted verdict (family
    rows) and the smallest effect ``n`` could settle."""
    untrained = untrained or {}
    rows, samples = [], []
    for claim in CLAIMS + AA_CHECKS if claims is None else claims:
        p = _finite(float(claim(paper)))
        per_seed, left_out = {}, {}
        for seed, values in sorted(ours.items()):
            x, why = _per_seed(claim, values, untrained.get(seed, ()))
            per_seed[seed] = x
            if why:
                left_out[seed] = why
        used = [seed for seed in per_seed if seed not in left_out]
        sample = Sample.of([per_seed[s] for s in used])
        p_holds, p_contradicted = claim.rule.p_values(sample)
        p_value = two_sided(p_holds, p_contradicted)
        verdict = verdict_text(decide(p_value, p_holds, p_contradicted), sample)
        iv = sample.interval()
        rows.append(
            {
                "id": claim.id,
                "claim": claim.text,
                "statistic": claim.statistic,
                "rule": claim.rule.describe() if not claim.aa else "= 0 (expected inconclusive)",
                "paper": p,
                "paper_quoted": claim.quoted,
                "holds_in_paper": None if p is None or claim.aa else bool(claim.rule.holds_at(p)),
                "ours_per_seed": {str(s): _finite(x) for s, x in per_seed.items()},
                "seeds_used": used,
                "left_out": {str(s): why for s, why in left_out.items()},
                "n_seeds": sample.n,
                "ours_mean": _finite(iv.mean),
                "ours_sd": _finite(sample.sd),
                "ours_ci95": _finite(iv.half_width),
                "p_holds": _finite(p_holds),
                "p_contradicted": _finite(p_contradicted),
                "p_value": _finite(p_value),
                "verdict": AA_VERDICTS.get(verdict, verdict) if claim.aa else verdict,
                "min_effect": _finite(min_effect(sample)),
                "family": claim.family,
                "aa_check": claim.aa,
            }
        )
        samples.append(sample)
    family = [(r, sample) for r, sample in zip(rows, samples) if r["family"]]
    m = len(family)
    adjusted = holm([math.nan if r["p_value"] is None else r["p_value"] for r, _ in family])
    for (r, sample), p_holm in zip(family, adjusted):
        ph = math.nan if r["p_holds"] is None else r["p_holds"]
        pc = math.nan if r["p_contradicted"] is None else r["p_contradicted"]
        code = decide(p_holm, ph, pc)  # nothing measured: p_holm is 1, never decided
        r["holm_m"] = m
        r["p_holm"] = float(p_holm)
        r["holm_verdict"] = verdict_text(code, sample)
        r["min_effect_holm"] = _finite(min_effect(sample, ALPHA / m))
    for r in rows:
        if not r["family"]:
            r.update(holm_m=None, p_holm=None, holm_verdict=None, min_effect_holm=None)
    return rows


# ----------------------------------------------------------------------------- rendering


def _num(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _ours(c: dict) -> str:
    iv = Interval(
        math.nan if c["ours_mean"] is None else c["ours_mean"],
        math.nan if c["ours_ci95"] is None else c["ours_ci95"],
        c["n_seeds"],
    )
    return iv.text()


def _n(c: dict) -> str:
    if not c["left_out"]:
        return str(c["n_seeds"])
    seeds = ", ".join(c["left_out"])
    return f"{c['n_seeds']} (seed{'s' if len(c['left_out']) > 1 else ''} {seeds} left out)"


def _effect(c: dict) -> str:
    if c["min_effect"] is None:
        return "-"
    return f"{c['min_effect']:.2f} / {_num(c['min_effect_holm'])}"


def render_claims(claims: list[dict], level: int = 2) -> list[str]:
    """Markdown lines: the family's table (one row per claim), the seeds left out and why, then
    the A/A checks in a section of their own (``level``: its heading's depth)."""
    family = [c for c in claims if c["family"]]
    lines = [
        "| # | claim | statistic | holds if | paper | ours (mean ± 95% CI) | n | verdict (95%) "
        "| Holm verdict | smallest settled effect (per claim / Holm) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, c in enumerate(family, 1):
        lines.append(
            f"| {k} | {c['claim']} | {c['statistic']} | {c['rule']} | {_num(c['paper'])} "
            f"| {_ours(c)} | {_n(c)} | {_verdict(c, 'verdict')} | {_verdict(c, 'holm_verdict')} "
            f"| {_effect(c)} |"
        )
    left = [
        f"- {k} ({c['id']}): seed {seed} left out: {why}"
        for k, c in enumerate(family, 1)
        for seed, why in c["left_out"].items()
    ]
    lines += ["", "Seeds left out: none." if not left else "Seeds left out:", *left]
    lines += [
        "",
        f"{'#' * level} The A/A checks (outside the family)",
        "",
        "| check | statistic | ours (mean ± 95% CI) | n | verdict | smallest settled effect |",
        "|---|---|---|---|---|---|",
    ]
    for c in (c for c in claims if c["aa_check"]):
        lines.append(
            f"| {c['claim']} | {c['statistic']} | {_ours(c)} | {_n(c)} | {_verdict(c, 'verdict')} "
            f"| {_num(c['min_effect'])} |"
        )
        lines += [f"| | seed {s} left out: {why} | | | | |" for s, why in c["left_out"].items()]
    return lines


ONE_SEED, NO_VALUE = "none: one seed", "none: no value"


def _verdict(c: dict, key: str) -> str:
    """A verdict as the table shows it: with fewer than two seeds there is none to show."""
    return {0: NO_VALUE, 1: ONE_SEED}.get(c["n_seeds"], c[key])


def verdict_note(claims: list[dict]) -> str:
    """What the verdicts mean, with the family's size and the critical t at the usual n."""
    family = [c for c in claims if c["family"]]
    m = len(family)
    ns = [c["n_seeds"] for c in family]
    n = max(set(ns), key=ns.count) if ns else 0
    if ns and max(ns) == 1:
        return (
            f"**One seed: no claim is decided.** Each statistic above is a single value, with no "
            "interval to test; its sign says nothing the seed's noise could not. The claims need "
            "two or more seeds (`dvc exp run -S 'sweep_budget.seeds=[0,1,2]'`), and the Holm "
            f"family of {m} claims many more at this budget's spread (the calibration report's "
            "power table)."
        )
    at_n = ""
    if n >= 2:
        at_n = (
            f" At n = {n} seeds (df = {n - 1}) a claim is decided when its statistic lies at "
            f"least t = {t_critical(ALPHA, n):.2f} standard errors from its threshold, and under "
            f"Holm's strictest step t = {t_critical(ALPHA / m, n):.2f}: the last column gives "
            "that distance in the statistic's own units (per claim / under Holm), so an effect "
            "smaller than it cannot be settled with this many seeds."
        )
    return (
        "*verdict (95%)*: each claim on its own, from one-sided Student-t tests at 0.025 in "
        "each direction (two-sided 5%), the same as its 95% interval lying wholly on one side of "
        "the threshold: *holds* (on the paper's side), *contradicted* (on the other side), "
        "*inconclusive* (it straddles the threshold); an equivalence claim (within ±tol) holds "
        "when both one-sided tests (TOST) put it inside. "
        f"*Holm verdict*: the same tests, Holm-Bonferroni adjusted over the family of all {m} "
        f"claims (m = {m}; the A/A checks are not in it), so that the chance of any false "
        "decisive verdict among them is at most 5%. "
        f"*{NO_SPREAD}*: every seed gave the same value, so no noise was measured and nothing "
        f"is decided; one seed is {INCONCLUSIVE}. *n*: the seeds used; a seed is left out, and "
        "named with the reason, when an entry the claim reads did not train in it (its final "
        "model no better than its start model) or has no value." + at_n
    )
