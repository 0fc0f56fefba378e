"""Stage `tables`: Tables II-VI from the cell results, in the paper's row and column order, and
the side-by-side with the paper (values and qualitative claims).

Reads: results/cells/*/cells.json   Writes: reports/tables/table{2..6}.{md,csv,tex},
reports/tables/paper_vs_ours.md, reports/tables/claims.{json,md}, reports/tables/fogl_summary.md,
reports/tables/learning_curves.png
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


def load_cells() -> dict[str, dict]:
    cells = {}
    for group in sweep_groups():
        f = RESULTS / group / "cells.json"
        if not f.is_file():
            raise DataError(f"{f}: missing (run the cells@{group} stage)")
        for cell in json.loads(f.read_text())["cells"]:
            cells[cell["cell"]] = cell
    return cells


def fogl_summary(cells: dict[str, dict]) -> str:
    """FOGL-X versus X on Table II's columns: accuracy, Step-1 length, clusters, eliminations,
    agreement of the clusters with the robots' categories, and bytes communicated."""
    lines = [
        "# FOGL versus its base algorithm (Table II: no data on the server)",
        "",
        "ARI: adjusted Rand index of the Step-2 clusters (non-eliminated robots) against the robots' dominant categories and against their home/office group (1 = the same grouping, about 0 = chance). Each of the 20 robots has its own dominant category, so the category ARI is 1 only when every robot is its own cluster and 0 whenever any two share one. Bytes: all rounds, down (server to robots, including Step 1's model exchange for cross-evaluation) / up.",
        "",
        "| cell | accuracy (%) | base (%) | Step-1 rounds | clusters | eliminated | ARI category | ARI home/office | GB down / up | base GB down / up |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    from fogl.method.fogl import cluster_agreement

    for label, cell in cells.items():
        if cell["variant"] != "fogl" or cell["scenario"] != "none":
            continue
        base = cells[label.replace("fogl-", "", 1)]
        fogl = cell["fogl"]
        ari = cluster_agreement(fogl["clusters"], fogl["dominant_categories"])
        lines.append(
            f"| {label.split('|server')[0].replace('|', ' ')} | {cell['accuracy']:.2f} | {base['accuracy']:.2f} | {fogl['step1_rounds']} | {len(fogl['clusters'])} | {len(fogl['eliminated'])} | "
            f"{ari['ari_category']:.2f} | {ari['ari_home_office']:.2f} | {cell['bytes_down'] / 1e9:.2f} / {cell['bytes_up'] / 1e9:.3f} | {base['bytes_down'] / 1e9:.2f} / {base['bytes_up'] / 1e9:.3f} |"
        )
    return "\n".join(lines) + "\n"


def baseline_curves(cells: dict[str, dict], out: Path) -> None:
    from fogl.plots import learning_curves

    wanted = ["oracle|IID", "fedavg|IID", "fedavg|r=1", "fogl-fedavg|r=1", "fednova|r=1", "fogl-fednova|r=1"]
    curves = {key: cells[f"{key}|server=none|grconvnet|init=scratch"]["history"] for key in wanted}
    learning_curves(curves, out, title="Test accuracy per round (Table II cells)")


def main() -> None:
    cells = load_cells()
    accuracy = {label: cell["accuracy"] for label, cell in cells.items()}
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
        checked = ["| claim | paper | ours | holds here |", "|---|---|---|---|"]
        for c in claims:
            verdict = "n/a" if c["holds_in_ours"] is None else ("yes" if c["holds_in_ours"] else "no")
            checked.append(f"| {c['claim']} | {c['paper']:.2f} | {c['ours']:.2f} | {verdict} |")
        (tmp / "paper_vs_ours.md").write_text("\n".join(side + ["## The paper's claims, checked", ""] + checked) + "\n")
        (tmp / "claims.md").write_text("# The paper's claims, checked\n\n" + "\n".join(checked) + "\n")
        write_json(tmp / "claims.json", claims)
        (tmp / "fogl_summary.md").write_text(fogl_summary(cells))
        baseline_curves(cells, tmp / "learning_curves.png")
    held = sum(bool(c["holds_in_ours"]) for c in claims)
    print(f"tables: Tables II-VI from {len(accuracy)} cells; {held} of {len(claims)} of the paper's claims hold here")


if __name__ == "__main__":
    run(main)
