"""Rendering Tables II-VI (Markdown, CSV, LaTeX) and a side-by-side with the paper's numbers
(``paper_tables.csv`` beside this file)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..experiments.paper import Table, cell_for

PAPER_CSV = Path(__file__).with_name("paper_tables.csv")


def load_paper() -> dict[tuple[int, str, str], float | None]:
    with PAPER_CSV.open() as f:
        return {
            (int(r["table"]), r["algorithm"], r["column"]): None
            if r["value"] == "-"
            else float(r["value"])
            for r in csv.DictReader(f)
        }


# ----------------------------------------------------------------------------- rendering


def table_values(table: Table, accuracy: dict[str, float]) -> list[list[float | None]]:
    """Our accuracy (%) per row and column (``accuracy``: cell label -> final accuracy); None =
    "-"."""
    out = []
    for row in table.rows:
        values = []
        for column in table.columns:
            spec = cell_for(table, row, column)
            values.append(None if spec is None else accuracy.get(spec.label))
        out.append(values)
    return out


def _fmt(v: float | None) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2f}"


def render_markdown(table: Table, values) -> str:
    head = "| Algorithm | " + " | ".join(c.name for c in table.columns) + " |"
    lines = [
        f"**Table {_roman(table.number)}.** {table.title} (grasp accuracy, %)",
        "",
        head,
        "|" + "---|" * (len(table.columns) + 1),
    ]
    for row, vals in zip(table.rows, values):
        lines.append(f"| {row} | " + " | ".join(_fmt(v) for v in vals) + " |")
    return "\n".join(lines) + "\n"


def render_csv_rows(table: Table, values) -> list[list[str]]:
    rows = [["algorithm", *[c.name for c in table.columns]]]
    rows += [[row, *[_fmt(v) for v in vals]] for row, vals in zip(table.rows, values)]
    return rows


def render_latex(table: Table, values) -> str:
    cols = "l" + "r" * len(table.columns)
    body = "\n".join(
        f"{row} & " + " & ".join(_fmt(v) for v in vals) + r" \\"
        for row, vals in zip(table.rows, values)
    )
    header = (
        " & ".join(["Algorithm", *[c.name.replace("r=", "$r=$") for c in table.columns]]) + r" \\"
    )
    return (
        "\\begin{table}[t]\n\\centering\n"
        f"\\caption{{{table.title} (grasp accuracy, \\%)}}\n"
        f"\\begin{{tabular}}{{{cols}}}\n\\hline\n{header}\n\\hline\n{body}\n"
        "\\hline\n\\end{tabular}\n\\end{table}\n"
    )


def render_side_by_side(table: Table, values, paper) -> str:
    head = "| Algorithm | " + " | ".join(f"{c.name} ours / paper" for c in table.columns) + " |"
    lines = [
        f"### Table {_roman(table.number)}: {table.title}",
        "",
        head,
        "|" + "---|" * (len(table.columns) + 1),
    ]
    for row, vals in zip(table.rows, values):
        cells = [
            f"{_fmt(v)} / {_fmt(paper.get((table.number, row, c.name)))}"
            for c, v in zip(table.columns, vals)
        ]
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _roman(n: int) -> str:
    return {2: "II", 3: "III", 4: "IV", 5: "V", 6: "VI"}[n]
