"""Rendering Tables II-VI (Markdown, CSV, LaTeX) and a side-by-side with the paper's numbers
(``paper_tables.csv`` beside this file)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..experiments.paper import Table, cell_for
from .intervals import Interval, mean_ci
from .measurement import binomial_error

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

CI_NOTE = "mean over seeds ± the half-width of its 95% confidence interval (Student t)"


def table_values(table: Table, accuracy: dict[str, list[float]]) -> list[list[Interval | None]]:
    """Our accuracy (%) per row and column over the seeds (``accuracy``: cell label -> its final
    accuracy per seed); None = "-"."""
    out = []
    for row in table.rows:
        values = []
        for column in table.columns:
            spec = cell_for(table, row, column)
            values.append(None if spec is None else mean_ci(accuracy.get(spec.label, ())))
        out.append(values)
    return out


def seed_values(tables, accuracy: dict[str, float]) -> dict[tuple[int, str, str], float | None]:
    """One seed's tables as the claims read them: (table, row, column) -> accuracy, None =
    "-" (``accuracy``: cell label -> that seed's final accuracy)."""
    out = {}
    for table in tables:
        for row in table.rows:
            for column in table.columns:
                spec = cell_for(table, row, column)
                out[(table.number, row, column.name)] = (
                    None if spec is None else accuracy.get(spec.label)
                )
    return out


def _fmt(v: Interval | float | None, sep: str = " ± ") -> str:
    if isinstance(v, Interval):
        return v.text(sep)
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2f}"


def render_markdown(table: Table, values, note: str = "") -> str:
    head = "| Algorithm | " + " | ".join(c.name for c in table.columns) + " |"
    lines = [
        f"**Table {_roman(table.number)}.** {table.title} (grasp accuracy, %: {CI_NOTE})",
        "",
        head,
        "|" + "---|" * (len(table.columns) + 1),
    ]
    for row, vals in zip(table.rows, values):
        lines.append(f"| {row} | " + " | ".join(_fmt(v) for v in vals) + " |")
    return "\n".join(lines + ([f"\n{note}"] if note else [])) + "\n"


def test_set_note(n_test: set[int]) -> str:
    """What one entry's test set can resolve: its size and the binomial standard error."""
    if not n_test:
        return ""
    n = min(n_test)
    sizes = "-".join(str(x) for x in sorted({n, max(n_test)}))
    return (
        f"Each run is scored on {sizes} test images (the split's test images and any held-out "
        f"views): one run's binomial standard error near 50% is {binomial_error(n):.1f} points."
    )


CSV_HEADER = ["algorithm", "column", "mean", "ci95", "n_seeds"]


def render_csv_rows(table: Table, values) -> list[list[str]]:
    """Long layout, one entry per line: ``algorithm, column, mean, ci95, n_seeds``; ``ci95`` is
    the half-width of the 95% interval (empty with one seed), an entry the paper leaves out has
    ``-`` as its mean and ``n_seeds`` 0."""
    rows = [CSV_HEADER]
    for row, vals in zip(table.rows, values):
        for column, v in zip(table.columns, vals):
            if v is None or v.n == 0:
                rows.append([row, column.name, "-", "", "0"])
                continue
            ci = "" if math.isnan(v.half_width) else f"{v.half_width:.2f}"
            rows.append([row, column.name, f"{v.mean:.2f}", ci, str(v.n)])
    return rows


def render_latex(table: Table, values) -> str:
    cols = "l" + "r" * len(table.columns)
    body = "\n".join(
        f"{row} & " + " & ".join(_fmt(v, " $\\pm$ ") for v in vals) + r" \\"
        for row, vals in zip(table.rows, values)
    )
    header = (
        " & ".join(["Algorithm", *[c.name.replace("r=", "$r=$") for c in table.columns]]) + r" \\"
    )
    note = CI_NOTE.replace("±", "$\\pm$").replace("%", "\\%")
    return (
        "\\begin{table}[t]\n\\centering\n"
        f"\\caption{{{table.title} (grasp accuracy, \\%: {note})}}\n"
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
