"""Table layout, cell sharing, rendering, and the claim checks (known answers from the paper)."""

import pytest

from fogl.experiments.paper import TABLES, cell_for, sweep_groups
from fogl.reporting.claims import check_claims
from fogl.reporting.tables import load_paper, render_csv_rows, table_values


def test_230_unique_cells_in_one_group_per_table():
    groups = sweep_groups()
    assert list(groups) == ["table2", "table3", "table4", "table5", "table6"]
    assert [len(g) for g in groups.values()] == [36, 60, 60, 36, 38]
    cells = [c for g in groups.values() for c in g]
    assert len(cells) == len(set(cells)) == 230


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


def test_csv_layout_matches_the_paper():
    t5 = TABLES[3]
    rows = render_csv_rows(t5, table_values(t5, {}))
    assert rows[0] == [
        "algorithm",
        "scratch/IID",
        "scratch/r=1.0",
        "cornell/IID",
        "cornell/r=1.0",
        "jacquard/IID",
        "jacquard/r=1.0",
    ]
    assert rows[3][:3] == ["FedDfusion", "-", "-"]
    assert [r[0] for r in render_csv_rows(TABLES[0], table_values(TABLES[0], {}))[1:]] == [
        "Oracle",
        "Ensemble",
        "FedAvg",
        "FedProx",
        "FedNova",
        "FOGL-Avg",
        "FOGL-Prox",
        "FOGL-Nova",
    ]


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
    figures = {c["claim"]: c["paper"] for c in check_claims(paper, paper)}
    stated = {"13.22": 13.22, "4.7)": 4.7, "4.32)": 4.32, "0.90)": 0.90, "8.2)": 8.2}
    for marker, value in stated.items():
        (figure,) = [v for k, v in figures.items() if marker in k]
        assert figure == pytest.approx(value, abs=0.006)
    assert all(c["holds_in_paper"] for c in check_claims(paper, paper))


def test_longest_cells_are_scheduled_first():
    from fogl.experiments.pool import longest_first, relative_cost

    specs = sweep_groups()["table6"]
    order = longest_first(specs)
    assert sorted(order) == list(range(len(specs)))
    costs = [relative_cost(specs[i]) for i in order]
    assert costs == sorted(costs, reverse=True)
    assert specs[order[0]].backbone == "resnet50" and specs[order[-1]].backbone != "resnet50"
