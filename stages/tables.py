"""Stage `tables`: Tables II-VI from the cell results, in the paper's row and column order, and
the side-by-side with the paper (values and qualitative claims).

Reads: no params; results/cells/*/cells.json   Writes: reports/tables/table{2..6}.{md,csv,tex},
reports/tables/paper_vs_ours.md, reports/tables/claims.{json,md}, reports/tables/fogl_summary.md,
reports/tables/learning_curves.png
"""

import csv
import json
from pathlib import Path

from fogl.cli import run
from fogl.errors import DataError
from fogl.experiments.paper import TABLES, sweep_groups
from fogl.io import atomic_dir, write_json
from fogl.reporting.claims import check_claims
from fogl.reporting.summary import baseline_curves, fogl_summary
from fogl.reporting.tables import (
    load_paper,
    render_csv_rows,
    render_latex,
    render_markdown,
    render_side_by_side,
    table_values,
)

RESULTS = Path("results/cells")
OUT = Path("reports/tables")


def load_cells() -> dict[str, dict]:
    cells = {}
    for group in sweep_groups():
        f = RESULTS / group / "cells.json"
        if not f.is_file():
            raise DataError(f"{f}: missing (run the cells@{group} stage)")
        for cell in json.loads(f.read_text())["cells"]:
            cells[cell["cell"]] = cell
    return cells


def read_params(p) -> None:
    """The tables read no params: everything comes from the cell records."""


def main() -> None:
    cells = load_cells()
    accuracy = {label: cell["accuracy"] for label, cell in cells.items()}
    paper = load_paper()
    ours = {}
    with atomic_dir(OUT) as tmp:
        side = [
            "# Paper versus ours",
            "",
            "Grasp accuracy (%), ours / paper. Ours: the synthetic Cornell-format benchmark at "
            "the default scale (see the README).",
            "",
        ]
        for table in TABLES:
            values = table_values(table, accuracy)
            for row, vals in zip(table.rows, values):
                for column, v in zip(table.columns, vals):
                    ours[(table.number, row, column.name)] = v
            (tmp / f"table{table.number}.md").write_text(render_markdown(table, values))
            (tmp / f"table{table.number}.tex").write_text(render_latex(table, values))
            with (tmp / f"table{table.number}.csv").open("w", newline="") as f:
                csv.writer(f, lineterminator="\n").writerows(render_csv_rows(table, values))
            side.append(render_side_by_side(table, values, paper))
        claims = check_claims(paper, ours)
        checked = ["| claim | paper | ours | holds here |", "|---|---|---|---|"]
        for c in claims:
            verdict = (
                "n/a" if c["holds_in_ours"] is None else ("yes" if c["holds_in_ours"] else "no")
            )
            checked.append(f"| {c['claim']} | {c['paper']:.2f} | {c['ours']:.2f} | {verdict} |")
        (tmp / "paper_vs_ours.md").write_text(
            "\n".join(side + ["## The paper's claims, checked", ""] + checked) + "\n"
        )
        (tmp / "claims.md").write_text(
            "# The paper's claims, checked\n\n" + "\n".join(checked) + "\n"
        )
        write_json(tmp / "claims.json", claims)
        (tmp / "fogl_summary.md").write_text(fogl_summary(cells))
        baseline_curves(cells, tmp / "learning_curves.png")
    held = sum(bool(c["holds_in_ours"]) for c in claims)
    print(
        f"tables: Tables II-VI from {len(accuracy)} cells; {held} of {len(claims)} of the paper's "
        "claims hold here"
    )


if __name__ == "__main__":
    run(main)
