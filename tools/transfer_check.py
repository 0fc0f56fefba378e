"""The synthetic benchmark's cross-category transfer matrix (a model trained on one category
should transfer imperfectly to others, while one model trained on all categories does well),
written to reports/transfer.md and reports/figures/transfer_matrix.png.

    python tools/transfer_check.py

Each r = 1.0 robot (one category) trains alone from the seeded start with the cells' schedule
(study_budget.rounds rounds of study_budget.local_epochs epochs, the learning rate decayed every
round, as the local Ensemble's robots), and is scored on every category's test images
(fogl.experiments.transfer.transfer_matrix). The test split holds views of the very instances the
robots trained on; the calibration study (studies/dvc.yaml) scores unseen objects instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fogl.experiments import CellSpec, Datasets, build_run
from fogl.experiments.settings import Settings
from fogl.experiments.transfer import transfer_matrix
from fogl.reporting.figures import transfer_heatmap

ROOT = Path(__file__).resolve().parents[1]

OUT = ROOT / "reports" / "transfer.md"
FIG = ROOT / "reports" / "figures" / "transfer_matrix.png"


def summary(matrix: np.ndarray) -> tuple[float, float]:
    """(mean of the diagonal, mean off the diagonal), NaN cells (no test image) left out."""
    diag = np.diag(matrix)
    off = matrix[~np.eye(len(matrix), dtype=bool)]
    return float(np.nanmean(diag)), float(np.nanmean(off))


def main() -> None:
    from tqdm import tqdm

    data = Datasets.load(ROOT / "data/prepared/study/cornell")
    run = build_run(
        CellSpec("fedavg", 1.0), Settings.load(ROOT / "params.yaml", budget="study"), data
    )
    settings, env = run.settings, run.env
    categories = [data.cornell.index[int(row)]["category"] for row in env.test.rows]
    epochs = settings.rounds * settings.train.epochs
    bar = lambda xs: tqdm(xs, desc="transfer", unit="round")  # noqa: E731
    matrix, names = transfer_matrix(env, run.start, categories, settings.rounds, progress=bar)
    diag, off = summary(matrix)
    per_test = [sum(c == n for c in categories) for n in names]
    transfer_heatmap(
        matrix, names, FIG, f"Lone category models ({epochs} epochs) on each category's test images"
    )
    lines = [
        "# Cross-category transfer of the synthetic benchmark",
        "",
        f"Command: `python tools/transfer_check.py` (default params: {epochs} epochs = "
        "study_budget.rounds x study_budget.local_epochs, the learning rate x "
        f"{settings.train.lr_decay:g} "
        f"every round, train.precision = {settings.train.precision}). "
        "Row: the model of the robot holding only that category at r = 1.0; column: that "
        f"category's test images ({min(per_test)}-{max(per_test)} each). Grasp accuracy (%).",
        "",
        f"Mean on its own category: **{diag:.1f} %**; mean on the other categories: "
        f"**{off:.1f} %** (Oracle, one model on all categories, is in Table II).",
        "",
        "![transfer matrix](figures/transfer_matrix.png)",
        "",
        "| model of \\ test images of | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for name, row in zip(names, matrix):
        lines.append(
            f"| {name} | " + " | ".join("-" if np.isnan(v) else f"{v:.0f}" for v in row) + " |"
        )
    OUT.write_text("\n".join(lines) + "\n")
    print(f"transfer_check: own category {diag:.1f} %, others {off:.1f} %; report {OUT}")


if __name__ == "__main__":
    main()
