"""The premise study: its pre-registered claims on hand-made results (known answers, Holm over
F1-F3 only), the mechanism read from FOGL records, the report and figure, and one tiny real run
through the table cells' code."""

import json
import math

import numpy as np
import pytest

from fogl.config import Budget, Params
from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.paper import RATIOS
from fogl.experiments.spec import CellResult
from fogl.reporting.tables import load_paper
from fogl.studies import premise

from .tiny import PARAMS, TINY, tiny_prepared

R = [r for r, _ in RATIOS]
SEEDS = (0, 1, 2, 3, 4)


def _fogl_record(gains: list[list[float]]) -> dict:
    return {
        "clusters": [[0, 1], [2, 3]],
        "eliminated": [4],
        "dominant_categories": ["bottle", "box", "cooking", "can", "cup"],
        "step1": [
            {"eliminated": {str(k): 0 for k in range(len(g))}, "replacement_gain": g} for g in gains
        ],
        "step1_rounds": len(gains),
        "step1_by_rule": True,
    }


def _result(spec: CellSpec, accuracy: float, fogl=None) -> CellResult:
    res = CellResult(spec, accuracy, [], 1.0, 0, 0, fogl, n_test=100, start_accuracy=0.0)
    return res


def fake_results(fedavg, gains, noise=0.5, aa=0.3) -> list[CellResult]:
    """FedAvg at each r plus a seed offset and noise; FOGL = FedAvg + gains[r] + noise."""
    rng = np.random.default_rng(3)
    out = []
    for s in SEEDS:
        offset = 2.0 * s
        for k, (r, _) in enumerate(RATIOS):
            base = fedavg[k] + offset + rng.normal(0, noise)
            out.append(_result(CellSpec("fedavg", r, seed=s), base))
            fogl = base + gains[k] + rng.normal(0, noise)
            record = _fogl_record([[5.0, -1.0], [2.0]])
            out.append(_result(CellSpec("fedavg", r, "fogl", seed=s), fogl, record))
            if r in (0.0, 1.0):
                replica = base + rng.normal(0, aa)
                out.append(_result(CellSpec("fedavg", r, seed=s, replica=1), replica))
        out.append(_result(CellSpec("oracle", 0.0, seed=s), 92.0 + offset))
    return out


def _rows(results):
    return {c["id"]: c for c in premise.evaluate(results)["claims"]}


def test_the_family_is_three_claims_and_the_paper_gives_its_figures():
    assert [c.id for c in premise.FAMILY] == ["F1", "F2", "F3"]
    paper = load_paper()
    got = {c.id: float(c(paper)) for c in premise.CLAIMS}
    assert got["F1"] == pytest.approx(11.94, abs=0.005)
    assert got["F3"] == pytest.approx(-0.05, abs=0.005)
    assert got["F2"] == pytest.approx(12.5, abs=0.6)  # least-squares, the issue's +12.5
    assert got["P1"] == pytest.approx(37.81, abs=0.005)
    assert got["P2"] == pytest.approx(-42.13, abs=0.01)
    assert all(c.rule.holds_at(got[c.id]) for c in premise.FAMILY + premise.PREMISE)
    # the slope's noise factor: the norm of the least-squares weights over r = 0 ... 1
    w = (np.array(R) - np.mean(R)) / np.sum((np.array(R) - np.mean(R)) ** 2)
    assert premise.SLOPE_FACTOR == pytest.approx(np.linalg.norm(w))


def test_known_gains_are_found_and_holm_runs_over_the_family_only():
    results = fake_results([80, 78, 74, 70, 66], [0.0, 2.0, 4.0, 6.0, 8.0])
    rows = _rows(results)
    assert rows["F1"]["ours_mean"] == pytest.approx(8.0, abs=1.0)
    assert rows["F2"]["ours_mean"] == pytest.approx(8.0, abs=1.5)
    assert abs(rows["F3"]["ours_mean"]) < 1.0
    assert rows["P1"]["ours_mean"] == pytest.approx(14.0, abs=1.0)
    for i in ("F1", "F2", "F3"):
        assert rows[i]["family"] and rows[i]["holm_m"] == 3 and rows[i]["verdict"] == "holds"
        assert rows[i]["holm_verdict"] == "holds" and rows[i]["n_seeds"] == 5
    assert rows["P1"]["verdict"] == "holds" and rows["P2"]["verdict"] == "holds"
    for i in ("P1", "P2", "AA.IID", "AA.r=1.0"):
        assert not rows[i]["family"] and rows[i]["holm_verdict"] is None
    # Holm: the adjusted p-value of the smallest of three is 3 times it
    ps = sorted(rows[i]["p_value"] for i in ("F1", "F2", "F3"))
    smallest = min(("F1", "F2", "F3"), key=lambda i: rows[i]["p_value"])
    assert rows[smallest]["p_holm"] == pytest.approx(min(1.0, 3 * ps[0]))


def test_no_gain_is_not_a_finding_and_a_large_iid_cost_contradicts_f3():
    rows = _rows(fake_results([80, 80, 80, 80, 80], [-6.0, -6.0, -6.0, -6.0, -6.0]))
    assert rows["F1"]["verdict"] == "contradicted" and rows["F3"]["verdict"] == "contradicted"
    assert rows["F2"]["verdict"] == "inconclusive"
    assert rows["P1"]["verdict"] == "inconclusive"  # no skew cost: no premise either


def test_the_detectable_effects_come_from_the_aa_spread():
    from fogl.reporting.intervals import detectable_effect, detectable_margin

    ev = premise.evaluate(fake_results([80, 78, 74, 70, 66], [0, 2, 4, 6, 8], aa=1.0))
    rows = {c["id"]: c for c in ev["claims"]}
    sd = ev["aa_sd"]
    aa = [rows[i]["ours_sd"] for i in ("AA.IID", "AA.r=1.0")]
    assert sd == pytest.approx(math.sqrt((aa[0] ** 2 + aa[1] ** 2) / 2))
    assert rows["F1"]["detectable_80"] == pytest.approx(detectable_effect(sd, 5))
    assert rows["F1"]["detectable_80_holm"] == pytest.approx(detectable_effect(sd, 5, 0.05 / 3))
    slope = premise.SLOPE_FACTOR * sd
    assert rows["F2"]["detectable_80"] == pytest.approx(detectable_effect(slope, 5))
    assert rows["F3"]["detectable_80"] == pytest.approx(detectable_margin(sd, 5))
    assert rows["P1"]["detectable_80_holm"] is None


def test_an_untrained_cell_leaves_its_seed_out_of_the_claims_that_read_it():
    results = fake_results([80, 78, 74, 70, 66], [0, 2, 4, 6, 8])
    bad = next(x for x in results if x.spec == CellSpec("fedavg", 1.0, "fogl", seed=2))
    bad.start_accuracy = bad.accuracy  # final no better than the start: did not train
    rows = _rows(results)
    assert rows["F1"]["n_seeds"] == 4 and "2" in rows["F1"]["left_out"]
    assert rows["F3"]["n_seeds"] == 5  # reads IID only


def test_the_mechanism_per_r_is_read_from_the_fogl_records():
    mech = premise.mechanism(fake_results([80] * 5, [0] * 5))
    assert list(mech) == [c for _, c in RATIOS]
    m = mech["r=1.0"]
    assert m["runs"] == 5 and m["clusters"]["mean"] == 2 and m["eliminated"]["mean"] == 1
    assert m["eliminations_judged"] == 15  # three judged eliminations a run
    assert m["replacements_worse"]["mean"] == pytest.approx(100 / 3)
    assert m["step1_rounds"] == [2] * 5 and m["by_rule"] == 5
    assert m["eliminated_per_round"]["mean"] == pytest.approx(1.5)


def test_the_report_names_its_family_premise_and_mechanism(tmp_path):
    from fogl.experiments.settings import Settings

    settings = Settings.load(PARAMS, budget="study")
    paths = tmp_path / "p.md", tmp_path / "p.json", tmp_path / "figures" / "p.png"
    results = fake_results([80, 78, 74, 70, 66], [0, 2, 4, 6, 8])
    text = premise.report(results, settings, 1.0, "test machine", *paths)
    assert "`dvc repro studies/dvc.yaml:premise`" in text and "study budget" in text
    for i in ("F1", "F2", "F3", "P1", "P2", "AA.IID", "AA.r=1.0"):
        assert f"| {i} |" in text
    assert "## The mechanism, per r" in text and "| r=0.75 |" in text
    assert "pre-registered in" in text and paths[2].stat().st_size > 0
    record = json.loads(paths[1].read_text())
    assert record["family_size"] == 3 and record["equivalence_margin"] == 2.0
    assert len(record["curves"]["FedAvg"]) == 5 and record["curves"]["Oracle"]["n"] == 5


def test_a_tiny_study_runs_through_the_table_cells_judged():
    """The cells the stage runs: 13 a seed, each the table cells' own run; FOGL's judged."""
    from fogl.experiments.settings import Settings

    cells = premise.seed_cells(0)
    assert len(cells) == 13 and len(set(cells)) == 13
    assert sum(c.variant == "fogl" for c in cells) == 5 and sum(c.replica for c in cells) == 2
    p = Params.load(PARAMS).with_overrides(
        {
            **{k.replace("sweep_budget", "study_budget"): v for k, v in TINY.items()},
            "study_budget.rounds": 2,
            "study_budget.local_epochs": 1,
        }
    )
    settings = Settings.from_params(p, Budget.from_params(p, "study", (0,))).judged()
    prepared = tiny_prepared()
    data = Datasets(prepared, None, None)
    results = [run_cell(c, settings, data) for c in cells]
    mech = premise.mechanism(results)
    assert all(m["runs"] == 1 and m["eliminations_judged"] >= 0 for m in mech.values())
    values, _ = premise.seed_values(results)
    assert set(values[0]) == {premise._key(c) for c in cells}
