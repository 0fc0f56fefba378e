"""Table layout, cell sharing, rendering, and the claim checks (known answers from the paper)."""

from pathlib import Path

import numpy as np
import pytest

from fogl.experiments.paper import AA_CELLS, AA_ROW, TABLES, cell_for, sweep_groups
from fogl.reporting.claims import check_claims
from fogl.reporting.tables import load_paper, render_csv_rows, render_markdown, table_values

ROOT = Path(__file__).resolve().parents[1]


def test_232_unique_cells_in_one_group_per_table():
    # 230 table cells and Table II's two A/A replicas
    groups = sweep_groups()
    assert list(groups) == ["table2", "table3", "table4", "table5", "table6"]
    assert [len(g) for g in groups.values()] == [38, 60, 60, 36, 38]
    cells = [c for g in groups.values() for c in g]
    assert len(cells) == len(set(cells)) == 232
    assert sum(c.replica > 0 for c in cells) == 2


def test_every_cell_runs_once_per_seed():
    one, three = sweep_groups((0,)), sweep_groups((0, 1, 2))
    for group, cells in three.items():
        assert len(cells) == 3 * len(one[group])
        assert {(c.label, c.seed) for c in cells} == {
            (c.label, s) for c in one[group] for s in (0, 1, 2)
        }
    assert len({c.run_label for g in three.values() for c in g}) == 696


def test_shared_cells_are_the_same_run():
    t2, t3, t4, t5, t6 = TABLES
    iid = lambda t: next(c for c in t.columns if c.name.endswith("IID"))  # noqa: E731
    assert (
        cell_for(t2, "FedAvg", iid(t2))
        == cell_for(t3, "FedAvg", iid(t3))
        == cell_for(t4, "FedAvg", iid(t4))
    )
    assert cell_for(t5, "FOGL-Nova", t5.columns[0]) == cell_for(t2, "FOGL-Nova", t2.columns[0])
    assert cell_for(t6, "FOGL-Dfusion", t6.columns[4]) == cell_for(
        t3, "FOGL-Dfusion", t3.columns[0]
    )
    assert cell_for(t6, "Oracle", t6.columns[4]) == cell_for(t2, "Oracle", t2.columns[0])
    assert cell_for(t3, "FOGL-Avg", iid(t3)) != cell_for(
        t2, "FOGL-Avg", iid(t2)
    )  # FOGL uses the server set
    assert (
        cell_for(t2, "Oracle", t2.columns[1]) is None
        and cell_for(t5, "FedDfusion", t5.columns[0]) is None
    )


def test_csv_layout_is_long_with_mean_ci_and_seeds():
    t5 = TABLES[3]
    labels = {
        cell_for(t5, row, c).label: [50.0, 52.0, 55.0]
        for row in t5.rows
        for c in t5.columns
        if cell_for(t5, row, c) is not None
    }
    rows = render_csv_rows(t5, table_values(t5, labels))
    assert rows[0] == ["algorithm", "column", "mean", "ci95", "n_seeds", "not_trained"]
    assert [r[:2] for r in rows[1:7]] == [
        ["FedAvg", c]
        for c in (
            "scratch/IID",
            "scratch/r=1.0",
            "cornell/IID",
            "cornell/r=1.0",
            "jacquard/IID",
            "jacquard/r=1.0",
        )
    ]
    # mean 52.33, s = 2.517, half-width t(0.975, 2) * s / sqrt(3) = 4.303 * 1.453 = 6.25
    assert rows[1][2:] == ["52.33", "6.25", "3", "0"]
    assert ["FedDfusion", "scratch/IID", "-", "", "0", "0"] in rows  # "-" in the paper
    one_seed = render_csv_rows(t5, table_values(t5, {k: v[:1] for k, v in labels.items()}))
    assert one_seed[1][2:] == ["50.00", "", "1", "0"]  # no interval from one seed
    assert [r[0] for r in render_csv_rows(TABLES[0], table_values(TABLES[0], {}))[1::5]] == [
        "Oracle",
        "Ensemble",
        "FedAvg",
        "FedProx",
        "FedNova",
        "FOGL-Avg",
        "FOGL-Prox",
        "FOGL-Nova",
    ]
    md = render_markdown(t5, table_values(t5, labels))
    assert "| FedAvg | 52.33 ± 6.25 |" in md and "95% confidence interval" in md


def test_every_paper_number_has_a_cell_and_every_dash_none():
    paper = load_paper()
    for t in TABLES:
        for row in t.rows:
            for c in t.columns:
                assert (
                    (t.number, row, c.name) in paper and paper[(t.number, row, c.name)] is not None
                ) == (cell_for(t, row, c) is not None), (t.number, row, c.name)


def test_claim_checks_reproduce_the_papers_own_figures():
    paper = load_paper()
    claims = check_claims(paper, {0: paper})
    quoted = [c for c in claims if c["paper_quoted"] is not None]
    assert len(quoted) == 10
    for c in quoted:  # the paper's tables give the figures its text quotes, to rounding
        if c["id"] == "IV.light_drop":  # its text: 10.74 - 2.08; its tables: 10.74 - 2.28
            assert c["paper"] == pytest.approx(c["paper_quoted"] - 0.20, abs=0.01)
            continue
        if c["id"] == "III.vs_II":  # the same three rows: 1.15; its text's 1.7 mixes in two more
            assert c["paper"] == pytest.approx(1.15, abs=0.006)
            continue
        assert c["paper"] == pytest.approx(c["paper_quoted"], abs=0.011), c["id"]
    assert all(c["holds_in_paper"] for c in claims if not c["aa_check"])
    # one seed gives no interval, so nothing is decided
    assert {c["verdict"] for c in claims} == {"inconclusive"}
    assert {c["holm_verdict"] for c in claims if c["family"]} == {"inconclusive"}


def _seed_tables(shift: dict[tuple[int, str, str], float], noise: float, seeds=5) -> dict:
    """The paper's tables once per seed, with the A/A replicas equal to FedAvg: every entry
    moved by the same seeded noise within a seed (a shared partition and start model) and by a
    little noise of its own (0.5 points), plus ``shift`` on some entries."""
    paper = load_paper()
    paper |= {(2, AA_ROW, c): paper[(2, "FedAvg", c)] for c in AA_CELLS}
    rng = np.random.default_rng(0)
    out = {}
    for seed in range(seeds):
        common = rng.normal(0, noise)
        out[seed] = {
            k: None if v is None else v + common + rng.normal(0, 0.5) + shift.get(k, 0.0)
            for k, v in paper.items()
        }
    return out


def test_claim_verdicts_hold_contradict_and_stay_inconclusive():
    # the noise shared within a seed cancels in a paired difference; what is left is small: the
    # paper's Table III gain holds, per claim and under Holm
    paper = load_paper()
    claims = {c["id"]: c for c in check_claims(paper, _seed_tables({}, 5.0))}
    table3 = claims["III.gain"]
    assert table3["verdict"] == table3["holm_verdict"] == "holds"
    assert table3["ours_mean"] == pytest.approx(4.7, abs=0.3) and table3["n_seeds"] == 5
    # the A/A checks: outside the family, their noise measured, reported as they come out
    aa = [c for c in claims.values() if c["aa_check"]]
    assert [c["id"] for c in aa] == ["AA.IID", "AA.r=1.0"]
    assert all(c["ours_ci95"] > 0 and c["holm_verdict"] is None for c in aa)
    assert all(c["verdict"] == "inconclusive" for c in aa)  # so it came out, here
    # FOGL made worse than its base in every Table III entry: contradicted
    worse = {
        (3, f"FOGL-{s}", c): -10.0
        for s in ("Avg", "Prox", "Nova", "Distill", "Dfusion")
        for c in ("IID", "r=0.25", "r=0.5", "r=0.75", "r=1.0")
    }
    claims = {c["id"]: c for c in check_claims(paper, _seed_tables(worse, 5.0))}
    assert claims["III.gain"]["verdict"] == claims["III.gain"]["holm_verdict"] == "contradicted"
    # an A/A difference that is not noise is reported as such, not hidden
    off = {(2, AA_ROW, "IID"): 3.0}
    aa = next(c for c in check_claims(paper, _seed_tables(off, 5.0)) if c["id"] == "AA.IID")
    assert aa["verdict"] == "above 0" and aa["ours_mean"] == pytest.approx(3.0, abs=0.5)


def test_the_a_a_checks_are_replicas_outside_the_family():
    # FedAvg replica 1 against FedAvg at IID and r = 1.0; no other A/A check (FedNova - FedAvg
    # at IID is the same run in exact arithmetic and measured no noise)
    paper = load_paper()
    claims = check_claims(paper, _seed_tables({}, 1.0))
    aa = [c for c in claims if c["aa_check"]]
    assert len(aa) == 2 and not any(c["family"] for c in aa)
    assert all("FedAvg replica 1 minus FedAvg" in c["statistic"] for c in aa)
    assert not any("FedNova minus FedAvg" in c["statistic"] for c in claims)
    assert sum(c["family"] for c in claims) == 22


def test_longest_cells_are_scheduled_first():
    from fogl.experiments.pool import longest_first, relative_cost

    specs = sweep_groups()["table6"]
    order = longest_first(specs)
    assert sorted(order) == list(range(len(specs)))
    costs = [relative_cost(specs[i]) for i in order]
    assert costs == sorted(costs, reverse=True)
    assert specs[order[0]].backbone == "resnet50" and specs[order[-1]].backbone != "resnet50"


def test_a_zero_accuracy_is_a_value_not_a_gap():
    from fogl.reporting.claims import CLAIMS

    (light,) = [c for c in CLAIMS if c.id == "III.light_close"]
    zeros = {k: (None if v is None else 0.0) for k, v in load_paper().items()}
    assert light(zeros) == 0.0
    row = next(c for c in check_claims(load_paper(), {0: zeros}) if c["id"] == "III.light_close")
    assert row["n_seeds"] == 1 and row["left_out"] == {} and row["ours_mean"] == 0.0


def test_a_seed_without_an_accuracy_is_counted_not_dropped():
    """A NaN seed is left out of the mean, and the entry says how many seeds it is over."""
    from fogl.reporting.tables import MISSING_NOTE

    table = next(t for t in TABLES if t.number == 2)
    spec = cell_for(table, "FedAvg", table.columns[0])
    values = table_values(table, {spec.label: [50.0, float("nan"), 54.0]})
    entry = values[table.rows.index("FedAvg")][0]
    assert (entry.n, entry.seeds, entry.missing, entry.mean) == (2, 3, 1, 52.0)
    assert entry.text().endswith("(n = 2 of 3)")
    md = render_markdown(table, values)
    assert "(n = 2 of 3)" in md and MISSING_NOTE in md
    rows = {(r[0], r[1]): r for r in render_csv_rows(table, values)[1:]}
    assert rows[("FedAvg", table.columns[0].name)][4] == "2"  # n_seeds counts what was used
    full = table_values(table, {spec.label: [50.0, 52.0, 54.0]})
    assert not full[table.rows.index("FedAvg")][0].missing
    assert MISSING_NOTE not in render_markdown(table, full)


def test_the_caption_states_the_budget_and_its_seeds():
    from fogl.config import Budget

    table = next(t for t in TABLES if t.number == 2)
    one = Budget("sweep", (0,), 24, 6, 2, 1.0, 6)
    md = render_markdown(table, table_values(table, {}), budget=one)
    assert "At the sweep budget: 6 rounds x 2 local epochs at 24 px" in md
    assert "seeds [0]" in md and "One seed: every entry is a single run" in md
    three = Budget("sweep", (0, 1, 2), 24, 6, 2, 0.75, 6)
    md = render_markdown(table, table_values(table, {}), budget=three)
    assert "learning rate x0.75 a round, seeds [0, 1, 2]" in md and "One seed" not in md


def test_table_vi_states_the_regressors_budget_and_their_narrowing():
    from fogl.experiments.settings import Settings
    from fogl.reporting.tables import regressors_caption

    s = Settings.load(ROOT / "params.yaml", budget="sweep")
    schedule = {"epochs": s.regressor_train.epochs, "batch_size": s.regressor_train.batch_size}
    text = regressors_caption(s.model, schedule, s.rounds)
    assert f"the sweep budget's {s.rounds} rounds" in text
    assert f"ResNet-50's bottleneck width {s.model.resnet50_width} (torchvision 64)" in text
    assert f"AlexNet's hidden layers {s.model.alexnet_hidden} wide (4096)" in text
    assert f"batch {s.regressor_train.batch_size}" in text
