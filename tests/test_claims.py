"""The paper's claims: each statistic on hand-made tables with known answers and on the paper's
own values, the Holm procedure, the null calibration of the verdicts (per claim and for the
family), zero-width intervals, and seeds left out when an entry they read did not train."""

import math

import numpy as np
import pytest

from fogl.experiments.paper import AA_ROW
from fogl.reporting.claims import AA_CHECKS, CLAIMS, check_claims, value_labels
from fogl.reporting.intervals import (
    ALPHA,
    Above,
    Below,
    Sample,
    Within,
    decide,
    holm,
    t_critical,
    two_sided,
    verdict_text,
)
from fogl.reporting.tables import load_paper

BY_ID = {c.id: c for c in CLAIMS + AA_CHECKS}
COLS = ("IID", "r=0.25", "r=0.5", "r=0.75", "r=1.0")


def _flat(changes: dict | None = None, level: float = 50.0) -> dict:
    """Every entry the paper has (and the A/A replicas) at ``level``; "-" stays None."""
    values = {k: None if v is None else level for k, v in load_paper().items()}
    values.update({(2, AA_ROW, c): level for c in ("IID", "r=1.0")})
    values.update(changes or {})
    return values


def _row(table: int, row: str, values, cols=COLS) -> dict:
    return {(table, row, c): v for c, v in zip(cols, values)}


def _all(table: int, row: str, value: float) -> dict:
    return _row(table, row, [value] * 5)


# hand-made tables (every other entry 50) and the statistic each claim must give
KNOWN = {
    # FedAvg falls by 10 points per quarter of r: slope -40 per unit r; the other six rows are
    # flat: mean slope -40 / 7
    "II.falls": (_row(2, "FedAvg", [90, 80, 70, 60, 50]), -40 / 7),
    # FOGL-Avg gains 1 point at r = 0.25, 0.5, 0.75, FOGL-Prox loses 1 at r = 1.0, the rest
    # tie: a mean gain of 2 / 12 over the 12 non-IID cells; the IID gain of 49 does not count
    "II.wins": (
        _row(2, "FOGL-Avg", [99, 51, 51, 51]) | {(2, "FOGL-Prox", "r=1.0"): 49.0},
        2 / 12,
    ),
    # FOGL-Avg gains 10 points at r = 1.0 only: the least-squares weights over r are
    # (-0.8, -0.4, 0, 0.4, 0.8), slope 8 for FOGL-Avg, 0 for the other two: mean 8 / 3
    "II.gain_trend": ({(2, "FOGL-Avg", "r=1.0"): 60.0}, 8 / 3),
    # the named cell only: a larger gain of FOGL-Avg at r = 1.0 does not count
    "II.prox_r1": ({(2, "FOGL-Prox", "r=1.0"): 63.22, (2, "FOGL-Avg", "r=1.0"): 80.0}, 13.22),
    # FOGL-Distill 5 points up in all 5 columns: 25 gains summing to 25
    "III.gain": (_all(3, "FOGL-Distill", 55.0), 1.0),
    # Table III's FOGL-Avg at 65 in the three middle columns: the nine cells of FOGL-Avg, -Prox,
    # -Nova there average 50 + 45 / 9 = 55, Table II's nine 50; its IID value, and the KD-based
    # FOGL rows Table II has no counterpart of, are not read
    "III.vs_II": (
        _row(3, "FOGL-Avg", [99, 65, 65, 65]) | _row(3, "FOGL-Distill", [99, 65, 65, 65]),
        5.0,
    ),
    # FedDistill at 56: the KD mean 53 against the average-based 50
    "III.kd_vs_avg": (_all(3, "FedDistill", 56.0), 3.0),
    # the baselines' gap 3 (as above), FOGL-Distill at 52 makes the FOGL gap 1: 3 - 1
    "III.gap_shrinks": (_all(3, "FedDistill", 56.0) | _all(3, "FOGL-Distill", 52.0), 2.0),
    # FOGL-Avg-l 5 below FOGL-Avg in 5 of the 25 cells
    "III.light_close": (_all(3, "FOGL-Avg-l", 45.0), 1.0),
    # FOGL-Nova-l 10 above FedNova in 5 of the 25 cells
    "III.light_gain": (_all(3, "FOGL-Nova-l", 60.0), 2.0),
    # Table IV's FedDfusion at 40: the KD mean 45 there against 50 in Table III
    "IV.kd_drop": (_all(4, "FedDfusion", 40.0), 5.0),
    # Table IV's FOGL-Dfusion 4 above FedDfusion in 5 of 10 cells
    "IV.kd_gain": (_all(4, "FOGL-Dfusion", 54.0), 2.0),
    # Table IV's KD-based FOGL at 41: 50 - 41
    "IV.avg_vs_kd": (_all(4, "FOGL-Distill", 41.0) | _all(4, "FOGL-Dfusion", 41.0), 9.0),
    # FOGL-Distill-l falls 20 (KD mean drop 10), FOGL-Nova-l 3 (average mean drop 1): 10 - 1
    "IV.light_drop": (_all(4, "FOGL-Distill-l", 30.0) | _all(4, "FOGL-Nova-l", 47.0), 9.0),
    # FedAvg Cornell-pretrained at IID 8 up: one of 8 cells (4 rows x 2 columns); FedDfusion
    # has no scratch value and is not read
    "V.cornell": (
        {(5, "FedAvg", "cornell/IID"): 58.0, (5, "FedDfusion", "cornell/IID"): 99.0},
        1.0,
    ),
    # FOGL-Nova Jacquard-pretrained at r = 1.0 8 below scratch: one of 8 cells
    "V.jacquard": ({(5, "FOGL-Nova", "jacquard/r=1.0"): 42.0}, 1.0),
    # FOGL-Avg on AlexNet at IID 6 up: one of 6 gains (3 pairs x 2 columns); ResNet-50's and
    # GR-ConvNet's rows are not read
    "VI.baselines.alexnet": ({(6, "FOGL-Avg", "alexnet/IID"): 56.0}, 1.0),
    "VI.baselines.resnet50": ({(6, "FOGL-Avg", "alexnet/IID"): 56.0}, 0.0),
    # FOGL-Nova-l on ResNet-50 at r = 1.0 3 below FOGL-Nova: one of 6
    "VI.light.resnet50": ({(6, "FOGL-Nova-l", "resnet50/r=1.0"): 47.0}, 0.5),
    "VI.light.grconvnet": ({(6, "FOGL-Dfusion-l", "grconvnet/IID"): 44.0}, 1.0),
    "VI.light.alexnet": ({(6, "FOGL-Dfusion-l", "grconvnet/IID"): 44.0}, 0.0),
    "VI.baselines.grconvnet": ({(6, "FedNova", "grconvnet/r=1.0"): 38.0}, 2.0),
    "AA.IID": ({(2, AA_ROW, "IID"): 52.5}, 2.5),
    "AA.r=1.0": ({(2, AA_ROW, "IID"): 52.5, (2, "FedAvg", "r=1.0"): 51.0}, -1.0),
}


def test_every_claim_has_a_known_answer():
    assert set(KNOWN) == set(BY_ID)
    assert len(CLAIMS) == 22 and len(AA_CHECKS) == 2


@pytest.mark.parametrize("claim_id", sorted(KNOWN))
def test_statistic_on_hand_made_tables(claim_id):
    changes, expected = KNOWN[claim_id]
    assert BY_ID[claim_id](_flat(changes)) == pytest.approx(expected, abs=1e-9)
    assert BY_ID[claim_id](_flat()) == 0.0  # nothing differs: no slope, gap or win (a tie)


def test_the_paper_values_give_the_papers_quoted_figures():
    paper = load_paper()
    got = {c.id: float(c(paper)) for c in CLAIMS}
    for claim in CLAIMS:
        if claim.quoted is None or claim.id in ("III.gap_shrinks", "III.vs_II", "IV.light_drop"):
            continue
        assert got[claim.id] == pytest.approx(claim.quoted, abs=0.006), claim.id
        assert f"{claim.quoted:g}" in claim.text  # the text says the figure it tests
    # 4.32 - 1.25: two figures, each rounded to 0.005
    assert got["III.gap_shrinks"] == pytest.approx(4.32 - 1.25, abs=0.011)
    # the same three FOGL rows with and without the server set: 1.15 on the paper's tables (its
    # text's 1.7 sets Table III's five FOGL rows against Table II's three)
    assert got["III.vs_II"] == pytest.approx(1.15, abs=0.006)
    assert "1.7" in BY_ID["III.vs_II"].text
    # 10.74 reproduces; the average-based FOGL-l fall by 2.28 on the paper's Tables III and IV,
    # where its text says 2.08
    from fogl.reporting.claims import _drop_3_to_4

    assert _drop_3_to_4(paper, ["FOGL-Distill-l", "FOGL-Dfusion-l"]) == pytest.approx(
        10.74, abs=0.005
    )
    assert _drop_3_to_4(paper, ["FOGL-Avg-l", "FOGL-Prox-l", "FOGL-Nova-l"]) == pytest.approx(
        2.28, abs=0.005
    )
    assert got["IV.light_drop"] == pytest.approx(10.736 - 2.2827, abs=0.001)
    # the figures the paper's tables give where its text quotes none
    assert got["VI.light.alexnet"] == pytest.approx(1.41, abs=0.005)
    assert got["VI.light.resnet50"] == pytest.approx(1.12, abs=0.005)
    assert got["VI.light.grconvnet"] == pytest.approx(0.35, abs=0.006)
    # FOGL beats its base in all 12 non-IID cells of the paper's Table II: a mean gain > 0
    assert got["II.wins"] > 0 and got["II.falls"] < -30
    gains = [
        paper[(2, f"FOGL-{s}", c)] - paper[(2, b, c)]
        for s, b in (("Avg", "FedAvg"), ("Prox", "FedProx"), ("Nova", "FedNova"))
        for c in ("r=0.25", "r=0.5", "r=0.75", "r=1.0")
    ]
    assert min(gains) > 0 and got["II.wins"] == pytest.approx(sum(gains) / 12)
    # every claim holds on the paper's own values
    assert all(c.rule.holds_at(got[c.id]) for c in CLAIMS)


def test_claim_rows_state_the_statistic_and_the_papers_figure():
    paper = load_paper()
    rows = check_claims(paper, {0: paper})
    for row in rows:  # every statistic says its units
        assert "(points" in row["statistic"] or row["statistic"].endswith("(%)")
    family = [r for r in rows if r["family"]]
    assert len(family) == 22 and all(r["holm_m"] == 22 for r in family)
    assert all(r["holds_in_paper"] for r in family)
    assert {r["verdict"] for r in rows} == {"inconclusive"}  # one seed decides nothing
    aa = [r for r in rows if r["aa_check"]]
    assert [r["paper"] for r in aa] == [None, None] and all(r["holm_verdict"] is None for r in aa)
    # and the rendered table shows no verdict from one seed, but says the claims need more
    from fogl.reporting.claims import NO_VALUE, ONE_SEED, render_claims, verdict_note

    text = "\n".join(render_claims(rows))
    assert "| inconclusive |" not in text and text.count(ONE_SEED) == 2 * 22
    assert text.count(NO_VALUE) == 2  # the paper has no A/A replica
    assert "One seed: no claim is decided" in verdict_note(rows)
    two = check_claims(paper, {0: paper, 1: paper})
    assert ONE_SEED not in "\n".join(render_claims(two))
    assert "| no spread measured |" in "\n".join(render_claims(two))  # the same value twice
    assert "One seed" not in verdict_note(two)


# ----------------------------------------------------------------------------- Holm


def test_holm_known_answer():
    # sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> 0.06 (the
    # adjusted values never decrease): at 5% the two smallest are decided, then the procedure
    # stops at 0.03 > 0.05 / 2
    adjusted = holm([0.01, 0.04, 0.03, 0.005])
    assert adjusted == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert list(adjusted < 0.05) == [True, False, False, True]
    # a claim with nothing measured stays in m and is never decided
    assert holm([0.01, math.nan]) == pytest.approx([0.02, 1.0])
    assert holm([0.6, 0.7]) == pytest.approx([1.0, 1.0])  # capped at 1
    # a family of one is the claim itself
    assert holm([0.0312]) == pytest.approx([0.0312])
    # draws along the last axis
    assert holm(np.array([[0.01, 0.04], [0.04, 0.01]])) == pytest.approx(
        np.array([[0.02, 0.04], [0.04, 0.02]])
    )


def test_p_value_verdicts_are_the_interval_verdicts():
    # the one-sided tests at 0.025 decide exactly when the 95% interval lies on one side
    rng = np.random.default_rng(3)
    for n in (2, 3, 5):
        x = rng.normal(
            rng.uniform(-6, 6, size=(600, 1)), rng.uniform(0.3, 4, size=(600, 1)), (600, n)
        )
        for rule in (Above(0.0), Above(50.0 / 25), Below(0.0), Within(2.0)):
            s = Sample.of(x)
            ph, pc = rule.p_values(s)
            codes = decide(two_sided(ph, pc), ph, pc)
            for k in range(len(x)):
                one = Sample.of(x[k])
                assert verdict_text(codes[k], one) == rule.verdict(one.interval()), (rule, x[k])
            # a family of one: Holm's adjusted p-value is the claim's own
            p = two_sided(ph, pc)
            assert holm(p[:, None])[:, 0] == pytest.approx(p)


def test_above_p_value_known_answer():
    # [1, 2, 3]: mean 2, s = 1, se = 1/sqrt(3), t = 2 sqrt(3) = 3.4641 with df 2:
    # P(T > 3.4641) = 0.5 (1 - t / sqrt(t^2 + 2)) = 0.5 (1 - 3.4641 / 3.7417) = 0.037090
    ph, pc = Above(0.0).p_values(Sample.of([1.0, 2.0, 3.0]))
    assert ph == pytest.approx(0.5 * (1 - 2 * math.sqrt(3) / math.sqrt(14)), rel=1e-9)
    assert pc == pytest.approx(1 - ph)
    assert two_sided(ph, pc) == pytest.approx(2 * ph)  # 0.0742: inconclusive at 95%
    # within +-2 (TOST) of [0.5, 0.6, 0.7]: t = (0.6 + 2) / 0.0577 and (0.6 - 2) / 0.0577
    s = Sample.of([0.5, 0.6, 0.7])
    ph, pc = Within(2.0).p_values(s)
    t_low, t_high = (0.6 + 2) / (0.1 / math.sqrt(3)), (0.6 - 2) / (0.1 / math.sqrt(3))
    from scipy import stats

    assert ph == pytest.approx(max(stats.t.sf(t_low, 2), stats.t.cdf(t_high, 2)))
    assert verdict_text(decide(two_sided(ph, pc), ph, pc), s) == "holds"


def test_holm_decides_less_than_the_claim_alone():
    # three seeds giving t = 6 against 0: decided alone (6 > 4.30), not under Holm's strictest
    # step for 22 claims (6 < 20.94), and decided under Holm only with a larger effect
    assert t_critical(ALPHA, 3) == pytest.approx(4.302652729, rel=1e-8)
    assert t_critical(ALPHA / 22, 3) == pytest.approx(20.94, abs=0.01)
    paper = load_paper()
    cell = (5, "FedAvg", "jacquard/IID")  # read by V.jacquard alone, one of its 8 differences

    def tables(mean: float) -> dict:
        # per seed V.jacquard = mean + shift, shift -1, 0, 1 (s = 1, se = 1 / sqrt(3)): the
        # cell moves by -8 times the change; every other claim is the same in every seed
        now = BY_ID["V.jacquard"](paper)
        return {
            seed: paper | {cell: paper[cell] - 8 * (mean + shift - now)}
            for seed, shift in enumerate((-1.0, 0.0, 1.0))
        }

    def row(mean: float) -> dict:
        return next(r for r in check_claims(paper, tables(mean)) if r["id"] == "V.jacquard")

    alone = row(6 / math.sqrt(3))  # t = 6
    assert alone["ours_mean"] == pytest.approx(6 / math.sqrt(3))
    assert alone["verdict"] == "holds" and alone["holm_verdict"] == "inconclusive"
    assert alone["min_effect"] == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert alone["min_effect_holm"] == pytest.approx(t_critical(ALPHA / 22, 3) / math.sqrt(3))
    # the other 21 measured no spread: they stay in m and the adjusted p-value is 22 p
    assert alone["p_holm"] == pytest.approx(22 * alone["p_value"])
    both = row(25 / math.sqrt(3))  # t = 25 > 20.94
    assert both["verdict"] == both["holm_verdict"] == "holds"
    contra = row(-25 / math.sqrt(3))
    assert contra["verdict"] == contra["holm_verdict"] == "contradicted"
    others = [
        r for r in check_claims(paper, tables(1.0)) if r["family"] and r["id"] != "V.jacquard"
    ]
    assert (
        {r["verdict"] for r in others}
        == {r["holm_verdict"] for r in others}
        == {"no spread measured"}
    )


# ----------------------------------------------------------------------------- null calibration


def test_null_per_statistic_each_claim_and_the_family_stay_near_5_percent():
    # every statistic exactly at its threshold (an equivalence claim at its bound), Gaussian
    # noise of 3 points per seed, 3 seeds, 4000 draws, through the report's tests
    rng = np.random.default_rng(20240611)
    draws, n = 4000, 3
    p, ph, pc = [], [], []
    for claim in CLAIMS:
        rule = claim.rule
        at = rule.tolerance if isinstance(rule, Within) else rule.threshold
        s = Sample.of(at + rng.normal(0.0, 3.0, size=(draws, n)))
        holds, contradicted = rule.p_values(s)
        p.append(two_sided(holds, contradicted))
        ph.append(holds)
        pc.append(contradicted)
    p, ph, pc = np.stack(p, -1), np.stack(ph, -1), np.stack(pc, -1)
    alone = decide(p, ph, pc) != 0
    bound = 0.05 + 3 * math.sqrt(0.05 * 0.95 / draws)  # 0.0603
    assert alone.mean(axis=0).max() <= bound
    assert alone.mean(axis=0).min() >= 0.035  # and the tests are not needlessly strict
    assert alone.any(axis=-1).mean() > 0.5  # 22 claims at 95%: a false verdict is likely
    family = decide(holm(p), ph, pc) != 0
    assert family.any(axis=-1).mean() <= bound  # Holm keeps the family at 5%


def _noisy_seed_values(rng, draws: int, seeds: int, sd: float = 3.0) -> list[dict]:
    """Whole tables with no effect anywhere: every cell 60 plus its own Gaussian noise (``sd``
    points, as an A/A spread), cells shared between tables sharing their draw; per seed, each
    value an array over the draws."""
    labels = value_labels()
    out = []
    for _ in range(seeds):
        cell = {label: 60.0 + rng.normal(0.0, sd, draws) for label in sorted(set(labels.values()))}
        out.append({key: cell[label] for key, label in labels.items()})
    return out


def _false_decisions(codes: np.ndarray) -> np.ndarray:
    """Which verdicts are false when nothing has any effect: any decision, except "holds" for the
    equivalence claim (FOGL-l within 2 points of FOGL is then true)."""
    false = codes != 0
    for k, claim in enumerate(CLAIMS):
        if isinstance(claim.rule, Within):
            false[..., k] = codes[..., k] == -1
    return false


def test_null_on_whole_tables_through_the_claims():
    # each claim's own statistic on whole noisy tables (2000 draws at once), then the report's
    # tests; the same tables one draw at a time through check_claims give the same verdicts
    rng = np.random.default_rng(7)
    draws, seeds = 2000, 3
    tables = _noisy_seed_values(rng, draws, seeds)
    stats_ = np.stack(
        [np.stack([np.asarray(c(t), dtype=float) for t in tables], -1) for c in CLAIMS], 1
    )  # (draws, claims, seeds)
    p, ph, pc, no_spread = [], [], [], []
    for k, claim in enumerate(CLAIMS):
        s = Sample.of(stats_[:, k])
        holds, contradicted = claim.rule.p_values(s)
        p.append(two_sided(holds, contradicted))
        ph.append(holds)
        pc.append(contradicted)
        no_spread.append(s.no_spread)
    p, ph, pc = np.stack(p, -1), np.stack(ph, -1), np.stack(pc, -1)
    alone, family = decide(p, ph, pc), decide(holm(p), ph, pc)
    bound = 0.05 + 3 * math.sqrt(0.05 * 0.95 / draws)  # 0.0646
    assert _false_decisions(alone).mean(axis=0).max() <= bound
    assert _false_decisions(family).any(axis=-1).mean() <= bound
    # the first draws, one at a time through check_claims: the same verdicts
    paper = load_paper()
    words = {1: "holds", -1: "contradicted", 0: "inconclusive"}
    for d in range(60):
        ours = {s: {k: float(v[d]) for k, v in t.items()} for s, t in enumerate(tables)}
        rows = check_claims(paper, ours)
        for k, r in enumerate(rows[: len(CLAIMS)]):
            assert r["id"] == CLAIMS[k].id and r["family"]
            spread = not no_spread[k][d]
            assert r["verdict"] == (words[int(alone[d, k])] if spread else "no spread measured")
            assert r["holm_verdict"] == (
                words[int(family[d, k])] if spread else "no spread measured"
            )
            if spread:
                assert r["p_value"] == pytest.approx(p[d, k], rel=1e-9, abs=1e-12)
        assert [r["n_seeds"] for r in rows if r["aa_check"]] == [3, 3]


def test_a_a_checks_come_out_as_noise():
    # the replica and FedAvg draw their own noise: the A/A difference is decided in about 5% of
    # the draws (each check a two-sided 5% test of a true 0)
    rng = np.random.default_rng(11)
    tables = _noisy_seed_values(rng, 4000, 3)
    for check in AA_CHECKS:
        s = Sample.of(np.stack([check(t) for t in tables], -1))
        ph, pc = check.rule.p_values(s)
        assert 0.04 <= np.mean(decide(two_sided(ph, pc), ph, pc) != 0) <= 0.06


# ----------------------------------------------------------------------------- zero width, failures


def test_a_zero_width_interval_is_never_decisive():
    # the same value in every seed: no noise measured, no verdict, per claim or under Holm
    s = Sample.of([0.08, 0.08, 0.08])
    assert s.no_spread and not s.measured and math.isnan(s.se)
    assert all(math.isnan(x) for x in Above(0.0).p_values(s))
    assert verdict_text(0, s) == "no spread measured"
    # values equal up to float rounding are no spread either
    assert Sample.of([0.1 + 0.2, 0.3, 0.3]).no_spread
    paper = load_paper()
    rows = check_claims(paper, {s: dict(paper) for s in range(3)})
    assert all(r["ours_ci95"] == pytest.approx(0.0, abs=1e-9) for r in rows if r["family"])
    assert {r["verdict"] for r in rows if r["family"]} == {"no spread measured"}
    assert {r["holm_verdict"] for r in rows if r["family"]} == {"no spread measured"}
    assert all(r["p_value"] is None and r["min_effect"] is None for r in rows if r["family"])


def test_a_failed_seed_is_reported_not_averaged():
    paper = load_paper()
    rng = np.random.default_rng(5)
    ours = {
        s: {k: None if v is None else v + rng.normal(0, 1) for k, v in paper.items()}
        for s in range(3)
    }
    broken = (3, "FedDfusion", "r=1.0")
    ours[2][broken] = 0.0  # a KD training failure: it would make "KD beats average" fail
    rows = {r["id"]: r for r in check_claims(paper, ours, {2: {broken}})}
    kd = rows["III.kd_vs_avg"]
    assert kd["n_seeds"] == 2 and kd["seeds_used"] == [0, 1]
    assert kd["left_out"] == {"2": "Table III FedDfusion r=1.0 did not train"}
    assert kd["ours_per_seed"]["2"] is not None  # shown, but not in the mean
    assert kd["ours_mean"] == pytest.approx(
        (kd["ours_per_seed"]["0"] + kd["ours_per_seed"]["1"]) / 2
    )
    assert rows["II.falls"]["n_seeds"] == 3 and rows["II.falls"]["left_out"] == {}
    # a missing value (NaN statistic) is left out the same way, with its own reason
    ours[1][(2, "FedProx", "r=1.0")] = None
    rows = {r["id"]: r for r in check_claims(paper, ours, {2: {broken}})}
    assert rows["II.prox_r1"]["left_out"] == {"1": "Table II FedProx r=1.0 has no value"}
    assert rows["II.prox_r1"]["n_seeds"] == 2
    # the A/A replicas absent from these tables: every seed left out, said why, n = 0
    aa = rows["AA.IID"]
    assert aa["n_seeds"] == 0 and aa["verdict"] == "inconclusive"
    assert aa["left_out"]["0"] == f"Table II {AA_ROW} IID has no value"
    with pytest.raises(ValueError):
        Sample.of([1.0, math.nan])  # the tests never drop a value silently
