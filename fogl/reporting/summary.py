"""The FOGL summary (FOGL-X against X on Table II's columns) and the learning-curve figure,
from the sweep's cell records."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..method.fogl import cluster_agreement
from .figures import learning_curves
from .intervals import mean_ci

_HEADER = [
    "# FOGL versus its base algorithm (Table II: no data on the server)",
    "",
    "ARI: adjusted Rand index of the Step-2 clusters (non-eliminated robots) against the robots' "
    "dominant categories and against their home/office group (1 = the same grouping, about 0 = "
    "chance). Each of the 20 robots has its own dominant category, so the category ARI is 1 only "
    "when every robot is its own cluster and 0 whenever any two share one. Bytes: all rounds, down "
    "(server to robots, including Step 1's model exchange for cross-evaluation) / up.",
    "",
    "Every figure is the mean over the seeds; accuracies are mean ± the half-width of the 95% "
    "interval.",
    "",
    "Step-1 rounds: the mean, and in brackets the seeds whose Step 1 the stopping rule ended (the "
    "others the cap). Eliminated per round: robots eq. (2) (or the server-set rule) eliminated in "
    "a Step-1 round; eliminated: the robots Step 2 leaves out. Bandwidth: the mean-shift "
    "bandwidth, points, mean over the Step-1 rounds.",
    "",
    "| cell | accuracy (%) | base (%) | Step-1 rounds | clusters | eliminated per round "
    "| eliminated | ARI category | ARI home/office | bandwidth | GB down / up "
    "| base GB down / up |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|",
]
CURVE_CELLS = (
    "oracle|IID",
    "fedavg|IID",
    "fedavg|r=1",
    "fogl-fedavg|r=1",
    "fednova|r=1",
    "fogl-fednova|r=1",
)


def mean(xs) -> float:
    return float(np.mean(list(xs)))


def fogl_summary(cells: dict[str, list[dict]]) -> str:
    """FOGL-X versus X on Table II's columns: accuracy, Step-1 length, clusters, eliminations,
    agreement of the clusters with the robots' categories, and bytes communicated, each the
    mean over the seeds (accuracies with their 95% interval). ``cells``: cell label -> the
    cell's records (one per seed) in ``results/cells/<table>/cells.json``."""
    lines = list(_HEADER)
    for label, runs in cells.items():
        if runs[0]["variant"] != "fogl" or runs[0]["scenario"] != "none":
            continue
        bases = cells[label.replace("fogl-", "", 1)]
        aris = [
            cluster_agreement(r["fogl"]["clusters"], r["fogl"]["dominant_categories"]) for r in runs
        ]

        name = label.split("|server")[0].replace("|", " ")
        traffic = (
            f"{mean(r['bytes_down'] for r in runs) / 1e9:.2f} / "
            f"{mean(r['bytes_up'] for r in runs) / 1e9:.3f}"
        )
        base_traffic = (
            f"{mean(r['bytes_down'] for r in bases) / 1e9:.2f} / "
            f"{mean(r['bytes_up'] for r in bases) / 1e9:.3f}"
        )
        lines.append(
            f"| {name} | {mean_ci(r['accuracy'] for r in runs).text()} "
            f"| {mean_ci(r['accuracy'] for r in bases).text()} "
            f"| {mean(r['fogl']['step1_rounds'] for r in runs):.1f} "
            f"({sum(r['fogl']['step1_by_rule'] for r in runs)}/{len(runs)}) "
            f"| {mean(len(r['fogl']['clusters']) for r in runs):.1f} "
            f"| {mean(mean(len(s['eliminated']) for s in r['fogl']['step1']) for r in runs):.1f} "
            f"| {mean(len(r['fogl']['eliminated']) for r in runs):.1f} "
            f"| {mean(a['ari_category'] for a in aris):.2f} "
            f"| {mean(a['ari_home_office'] for a in aris):.2f} "
            f"| {mean(mean(s['bandwidth'] for s in r['fogl']['step1']) for r in runs):.0f} "
            f"| {traffic} | {base_traffic} |"
        )
    return "\n".join(lines + [""] + step1_lengths(cells)) + "\n"


def step1_lengths(cells: dict[str, list[dict]]) -> list[str]:
    """How long Step 1 lasted over every FOGL run of every table, and what ended it."""
    runs = [r for rs in cells.values() for r in rs if r["variant"] != "none"]
    if not runs:
        return []
    counts: dict[int, list[int]] = {}
    for r in runs:
        counts.setdefault(r["fogl"]["step1_rounds"], [0, 0])[
            0 if r["fogl"]["step1_by_rule"] else 1
        ] += 1
    by_rule = sum(c[0] for c in counts.values())
    lines = [
        "## Step-1 length over all FOGL and FOGL-l runs (every table, every seed)",
        "",
        f"The stopping rule ended Step 1 in {by_rule} of {len(runs)} runs, the cap in the others.",
        "",
        "| Step-1 rounds | ended by the rule | ended by the cap |",
        "|---|---|---|",
    ]
    return lines + [f"| {n} | {c[0]} | {c[1]} |" for n, c in sorted(counts.items())]


def baseline_curves(cells: dict[str, list[dict]], out: Path) -> None:
    """Test accuracy per round of a few Table II cells (mean over the seeds), in one figure."""
    suffix = "|server=none|grconvnet|init=scratch"
    curves = {key: [r["history"] for r in cells[key + suffix]] for key in CURVE_CELLS}
    learning_curves(curves, out, title="Test accuracy per round (Table II cells, mean over seeds)")
