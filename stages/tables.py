"""Stage `tables`: Tables II-VI from the cell results, in the paper's row and column order, and
the side-by-side with the paper (values and qualitative claims).

Reads: results/cells/*/cells.json   Writes: reports/tables/table{2..6}.{md,csv,tex},
reports/tables/paper_vs_ours.md, reports/tables/claims.json
"""

import csv
import json
from pathlib import Path

from fogl.claims import check_claims
from fogl.errors import DataError
from fogl.io import atomic_dir, write_json
from fogl.stage import run
from fogl.tables import TABLES, load_paper, render_csv_rows, render_latex, render_markdown, render_side_by_side, sweep_groups, table_values

RESULTS = Path("results/cells")
OUT = Path("reports/tables")


def load_accuracies() -> dict[str, float]:
    accuracy = {}
    for group in sweep_groups():
        f = RESULTS / group / "cells.json"
        if not f.is_file():
            raise DataError(f"{f}: missing (run the cells@{group} stage)")
        for cell in json.loads(f.read_text())["cells"]:
            accuracy[cell["cell"]] = cell["accuracy"]
    return accuracy


def main() -> None:
    accuracy = load_accuracies()
    paper = load_paper()
    ours = {}
    with atomic_dir(OUT) as tmp:
        side = ["# Paper versus ours", "", "Grasp accuracy (%), ours / paper. Ours: the synthetic Cornell-format benchmark at the default scale (see the README).", ""]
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
        side += ["## The paper's claims, checked", "", "| claim | paper | ours | holds here |", "|---|---|---|---|"]
        for c in claims:
            verdict = "n/a" if c["holds_in_ours"] is None else ("yes" if c["holds_in_ours"] else "no")
            side.append(f"| {c['claim']} | {c['paper']:.2f} | {c['ours']:.2f} | {verdict} |")
        (tmp / "paper_vs_ours.md").write_text("\n".join(side) + "\n")
        write_json(tmp / "claims.json", claims)
    held = sum(bool(c["holds_in_ours"]) for c in claims)
    print(f"tables: Tables II-VI from {len(accuracy)} cells; {held} of {len(claims)} of the paper's claims hold here")


if __name__ == "__main__":
    run(main)
