"""The FOGL summary (FOGL-X against X on Table II's columns) and the learning-curve figure,
from the sweep's cell records."""

from __future__ import annotations

from pathlib import Path

from ..method.fogl import cluster_agreement
from .figures import learning_curves

_HEADER = [
    "# FOGL versus its base algorithm (Table II: no data on the server)",
    "",
    "ARI: adjusted Rand index of the Step-2 clusters (non-eliminated robots) against the robots' "
    "dominant categories and against their home/office group (1 = the same grouping, about 0 = "
    "chance). Each of the 20 robots has its own dominant category, so the category ARI is 1 only "
    "when every robot is its own cluster and 0 whenever any two share one. Bytes: all rounds, down "
    "(server to robots, including Step 1's model exchange for cross-evaluation) / up.",
    "",
    "| cell | accuracy (%) | base (%) | Step-1 rounds | clusters | eliminated | ARI category "
    "| ARI home/office | GB down / up | base GB down / up |",
    "|---|---|---|---|---|---|---|---|---|---|",
]
CURVE_CELLS = (
    "oracle|IID",
    "fedavg|IID",
    "fedavg|r=1",
    "fogl-fedavg|r=1",
    "fednova|r=1",
    "fogl-fednova|r=1",
)


def fogl_summary(cells: dict[str, dict]) -> str:
    """FOGL-X versus X on Table II's columns: accuracy, Step-1 length, clusters, eliminations,
    agreement of the clusters with the robots' categories, and bytes communicated.
    ``cells``: cell label -> the cell's record in ``results/cells/<table>/cells.json``."""
    lines = list(_HEADER)
    for label, cell in cells.items():
        if cell["variant"] != "fogl" or cell["scenario"] != "none":
            continue
        base = cells[label.replace("fogl-", "", 1)]
        fogl = cell["fogl"]
        ari = cluster_agreement(fogl["clusters"], fogl["dominant_categories"])
        name = label.split("|server")[0].replace("|", " ")
        traffic = f"{cell['bytes_down'] / 1e9:.2f} / {cell['bytes_up'] / 1e9:.3f}"
        base_traffic = f"{base['bytes_down'] / 1e9:.2f} / {base['bytes_up'] / 1e9:.3f}"
        lines.append(
            f"| {name} | {cell['accuracy']:.2f} | {base['accuracy']:.2f} | {fogl['step1_rounds']} "
            f"| {len(fogl['clusters'])} | {len(fogl['eliminated'])} | {ari['ari_category']:.2f} "
            f"| {ari['ari_home_office']:.2f} | {traffic} | {base_traffic} |"
        )
    return "\n".join(lines) + "\n"


def baseline_curves(cells: dict[str, dict], out: Path) -> None:
    """Test accuracy per round of a few Table II cells, in one figure."""
    suffix = "|server=none|grconvnet|init=scratch"
    curves = {key: cells[key + suffix]["history"] for key in CURVE_CELLS}
    learning_curves(curves, out, title="Test accuracy per round (Table II cells)")
