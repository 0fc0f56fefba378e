"""Stage `tables`: Tables II-VI from the cell results, in the paper's row and column order, and
the side-by-side with the paper (values and qualitative claims), every entry the mean over the
seeds with its 95% interval and every claim a verdict on a paired interval.

Reads: sweep_budget, model, regressors (Table VI's caption); results/cells/*/cells.json
Writes: reports/tables/table{2..6}.{md,csv,tex}, reports/tables/paper_vs_ours.md,
reports/tables/claims.{json,md}, reports/tables/fogl_summary.md, reports/tables/learning_curves.png

The claims read each seed's tables, and the A/A replicas (FedAvg with only the robots' training
stream redrawn) at ``(2, AA_ROW, column)``; a seed in which an entry a claim reads did not train
is left out of that claim, and the claim's row says so.
"""

import csv
import json
from collections import Counter
from pathlib import Path

from fogl.cli import run
from fogl.config import Budget, Params, sweep_budget
from fogl.errors import DataError
from fogl.experiments.paper import TABLES, sweep_groups
from fogl.experiments.settings import model_config, regressor_schedule
from fogl.io import atomic_dir, write_json
from fogl.models import ModelConfig
from fogl.reporting.claims import check_claims, render_claims, value_labels, verdict_note
from fogl.reporting.summary import baseline_curves, fogl_summary
from fogl.reporting.tables import (
    CI_NOTE,
    NOT_TRAINED_NOTE,
    any_untrained,
    load_paper,
    regressors_caption,
    render_csv_rows,
    render_latex,
    render_markdown,
    render_side_by_side,
    table_values,
    test_set_note,
)

RESULTS = Path("results/cells")
OUT = Path("reports/tables")


def load_cells(seeds: tuple[int, ...]) -> dict[str, list[dict]]:
    """Cell label -> its records, one per seed in ``seeds`` order."""
    runs: dict[tuple[str, int], dict] = {}
    groups = sweep_groups(seeds)
    for group in groups:
        f = RESULTS / group / "cells.json"
        if not f.is_file():
            raise DataError(f"{f}: missing (run the cells@{group} stage)")
        for cell in json.loads(f.read_text())["cells"]:
            if "trained" not in cell:
                raise DataError(f"{f}: {cell['cell']} has no 'trained' (rerun cells@{group})")
            runs[(cell["cell"], cell["seed"])] = cell
    cells: dict[str, list[dict]] = {}
    for spec in (s for specs in groups.values() for s in specs):
        if (spec.label, spec.seed) not in runs:
            raise DataError(f"{RESULTS}: no result of {spec.run_label} (rerun the cells stages)")
        cells.setdefault(spec.label, []).append(runs[(spec.label, spec.seed)])
    return cells


def read_params(p) -> tuple[Budget, ModelConfig, dict]:
    budget = sweep_budget(p)
    return budget, model_config(p, budget.size_px), regressor_schedule(p)


def main() -> None:
    budget, model, schedule = read_params(Params.load())
    seeds = budget.seeds
    cells = load_cells(seeds)
    accuracy = {label: [r["accuracy"] for r in runs] for label, runs in cells.items()}
    untrained = {label: sum(not r["trained"] for r in runs) for label, runs in cells.items()}
    paper = load_paper()
    note = test_set_note({r["n_test"] for runs in cells.values() for r in runs})
    ours, failures = {}, False
    with atomic_dir(OUT) as tmp:
        side = [
            "# Paper versus ours",
            "",
            "Grasp accuracy (%), ours / paper. Ours: the synthetic Cornell-format benchmark at "
            f"the sweep budget ({budget.text()}; see the README), {CI_NOTE}. {note}",
            "",
        ]
        for table in TABLES:
            values = table_values(table, accuracy, untrained)
            failures = failures or any_untrained(values)
            table_note = note
            if table.number == 6:
                table_note = f"{regressors_caption(model, schedule, budget.rounds)} {note}"
            (tmp / f"table{table.number}.md").write_text(
                render_markdown(table, values, table_note, budget)
            )
            (tmp / f"table{table.number}.tex").write_text(render_latex(table, values))
            with (tmp / f"table{table.number}.csv").open("w", newline="") as f:
                csv.writer(f, lineterminator="\n").writerows(render_csv_rows(table, values))
            side.append(render_side_by_side(table, values, paper))
        if failures:
            side.insert(5, f"{NOT_TRAINED_NOTE}\n")
        labels = value_labels()  # every entry and the A/A replicas -> its cell
        not_trained = {}
        for k, seed in enumerate(seeds):  # each seed's own tables: the claims pair within a seed
            ours[seed] = {key: accuracy[label][k] for key, label in labels.items()}
            not_trained[seed] = {
                key for key, label in labels.items() if not cells[label][k]["trained"]
            }
        claims = check_claims(paper, ours, not_trained)
        intro = (
            "Each statistic is computed per seed from that seed's tables, so every difference "
            "in it is paired (the same partition, start model and test images); ours is the "
            f"mean over the seeds used (of {len(seeds)}: {', '.join(map(str, seeds))}) ± the "
            f"half-width of its 95% interval (Student t). {verdict_note(claims)} {note}"
        )
        (tmp / "paper_vs_ours.md").write_text(
            "\n".join(
                side + ["## The paper's claims, checked", "", intro, ""] + render_claims(claims, 3)
            )
            + "\n"
        )
        (tmp / "claims.md").write_text(
            "# The paper's claims, checked\n\n"
            + intro
            + "\n\n"
            + "\n".join(render_claims(claims, 2))
            + "\n"
        )
        write_json(tmp / "claims.json", claims)
        (tmp / "fogl_summary.md").write_text(fogl_summary(cells))
        baseline_curves(cells, tmp / "learning_curves.png")
    family = [c for c in claims if c["family"]]
    per_claim = Counter(c["verdict"] for c in family)
    adjusted = Counter(c["holm_verdict"] for c in family)
    aa = ", ".join(f"{c['id'].removeprefix('AA.')} {c['verdict']}" for c in claims if c["aa_check"])
    n_failed = sum(v == len(seeds) for v in untrained.values())
    print(
        f"tables: Tables II-VI from {len(accuracy)} cells x {len(seeds)} seeds "
        f"({n_failed} not trained in any seed); of {len(family)} claims at 95% "
        f"{_counts(per_claim)}; Holm (m = {len(family)}) {_counts(adjusted)}; "
        f"A/A checks (expected inconclusive): {aa}"
    )


def _counts(verdicts: Counter) -> str:
    return (
        f"{verdicts['holds']} hold, {verdicts['contradicted']} contradicted, "
        f"{verdicts['inconclusive']} inconclusive, {verdicts['no spread measured']} no spread "
        "measured"
    )


if __name__ == "__main__":
    run(main)
