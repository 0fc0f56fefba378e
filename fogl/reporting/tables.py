"""Rendering Tables II-VI (Markdown, CSV, LaTeX) and a side-by-side with the paper's numbers
(``paper_tables.csv`` beside this file)."""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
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


NOT_TRAINED = "not trained"
DAGGER = "†"
NOT_TRAINED_NOTE = (
    f"*{NOT_TRAINED}*: in every seed the final model scores no better than the untrained start "
    f"model it began from; {DAGGER}: in some seeds (their count given), the mean includes them."
)
MISSING_NOTE = (
    "*n = k of N*: only k of the N seeds' runs gave an accuracy; the mean and interval are over "
    "those k."
)


@dataclass(frozen=True)
class Entry(Interval):
    """One table entry: the interval over the seeds, and how many seeds did not train (their
    final model no better than its start model) - such an entry is a training failure, not a
    result, and says so."""

    untrained: int = 0
    seeds: int = 0  # the seeds the entry ran over; more than n where a seed gave no accuracy

    @property
    def missing(self) -> int:
        """Seeds whose run gave no accuracy (NaN): left out of the mean, and said so."""
        return max(0, self.seeds - self.n)

    def text(self, sep: str = " ± ", dagger: str = DAGGER) -> str:
        if self.n and self.untrained == self.n:
            return NOT_TRAINED
        text = super().text(sep)
        text = f"{text} {dagger}{self.untrained}" if self.untrained else text
        return f"{text} (n = {self.n} of {self.seeds})" if self.missing else text


def table_values(
    table: Table, accuracy: dict[str, list[float]], untrained: dict[str, int] | None = None
) -> list[list[Entry | None]]:
    """Our accuracy (%) per row and column over the seeds (``accuracy``: cell label -> its final
    accuracy per seed; ``untrained``: cell label -> the seeds that did not train); None = "-"."""
    untrained = untrained or {}
    out = []
    for row in table.rows:
        values = []
        for column in table.columns:
            spec = cell_for(table, row, column)
            if spec is None:
                values.append(None)
                continue
            runs = list(accuracy.get(spec.label, ()))
            values.append(
                Entry(
                    **asdict(mean_ci(runs)),
                    untrained=untrained.get(spec.label, 0),
                    seeds=len(runs),
                )
            )
        out.append(values)
    return out


def any_untrained(values) -> bool:
    return any(v is not None and v.untrained for row in values for v in row)


def any_missing(values) -> bool:
    return any(v is not None and v.missing for row in values for v in row)


def _fmt(v: Entry | float | None, sep: str = " ± ", dagger: str = DAGGER) -> str:
    if isinstance(v, Entry):
        return v.text(sep, dagger)
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2f}"


def budget_caption(budget) -> str:
    """What a table ran at (a :class:`fogl.config.Budget`): its budget and seeds, and what one
    seed can show."""
    text = f"At the sweep budget: {budget.text()}."
    if len(budget.seeds) == 1:
        text += " One seed: every entry is a single run, with no interval."
    return text


REFERENCE_SIZES = {"alexnet_hidden": 4096, "resnet50_width": 64}  # torchvision's


def regressors_caption(model, schedule: dict, rounds: int) -> str:
    """Table VI's note: the budget and sizes AlexNet and ResNet-50 run at (``model``: a
    :class:`fogl.models.ModelConfig`; ``schedule``: their ``epochs`` and ``batch_size``),
    against torchvision's sizes."""
    epochs = f"{schedule['epochs']} local epoch" + ("" if schedule["epochs"] == 1 else "s")
    return (
        f"AlexNet and ResNet-50 train the sweep budget's {rounds} rounds with {epochs} a round "
        f"at batch {schedule['batch_size']}, on inputs resized to {model.alexnet_input_px} and "
        f"{model.resnet50_input_px} px, narrowed to fit the hour: ResNet-50's bottleneck width "
        f"{model.resnet50_width} (torchvision {REFERENCE_SIZES['resnet50_width']}), AlexNet's "
        f"hidden layers {model.alexnet_hidden} wide ({REFERENCE_SIZES['alexnet_hidden']})."
    )


def render_markdown(table: Table, values, note: str = "", budget=None) -> str:
    """The table in Markdown; ``budget`` (a :class:`fogl.config.Budget`) captions it."""
    head = "| Algorithm | " + " | ".join(c.name for c in table.columns) + " |"
    lines = [
        f"**Table {_roman(table.number)}.** {table.title} (grasp accuracy, %: {CI_NOTE})",
        *([budget_caption(budget)] if budget is not None else []),
        "",
        head,
        "|" + "---|" * (len(table.columns) + 1),
    ]
    for row, vals in zip(table.rows, values):
        lines.append(f"| {row} | " + " | ".join(_fmt(v) for v in vals) + " |")
    notes = [
        n
        for n in (
            note,
            NOT_TRAINED_NOTE if any_untrained(values) else "",
            MISSING_NOTE if any_missing(values) else "",
        )
        if n
    ]
    return "\n".join(lines + [f"\n{n}" for n in notes]) + "\n"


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


CSV_HEADER = ["algorithm", "column", "mean", "ci95", "n_seeds", "not_trained"]


def render_csv_rows(table: Table, values) -> list[list[str]]:
    """Long layout, one entry per line: ``algorithm, column, mean, ci95, n_seeds, not_trained``;
    ``ci95`` is the half-width of the 95% interval (empty with one seed), ``not_trained`` the
    seeds whose final model is no better than its start model; an entry the paper leaves out has
    ``-`` as its mean and ``n_seeds`` 0."""
    rows = [CSV_HEADER]
    for row, vals in zip(table.rows, values):
        for column, v in zip(table.columns, vals):
            if v is None or v.n == 0:
                rows.append([row, column.name, "-", "", "0", "0"])
                continue
            ci = "" if math.isnan(v.half_width) else f"{v.half_width:.2f}"
            rows.append([row, column.name, f"{v.mean:.2f}", ci, str(v.n), str(v.untrained)])
    return rows


def render_latex(table: Table, values) -> str:
    cols = "l" + "r" * len(table.columns)
    body = "\n".join(
        f"{row} & " + " & ".join(_fmt(v, " $\\pm$ ", "$^\\dagger$") for v in vals) + r" \\"
        for row, vals in zip(table.rows, values)
    )
    header = (
        " & ".join(["Algorithm", *[c.name.replace("r=", "$r=$") for c in table.columns]]) + r" \\"
    )
    note = CI_NOTE.replace("±", "$\\pm$").replace("%", "\\%")
    if any_untrained(values):
        note += "; " + NOT_TRAINED_NOTE.replace("*", "").replace(DAGGER, "$^\\dagger$")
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
