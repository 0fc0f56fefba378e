"""The worker time the premise study's cells took, from their records in the cell cache.

A stopped study resumes from the cell cache, so its report's wall time covers only the last run.
Each cached cell keeps its own wall time (``seconds``); summed over the study's cells and divided
by the pool's workers, they give what one uninterrupted run costs. Run from the repository root
after `dvc repro studies/dvc.yaml:premise`, on the machine that ran it (the cache is local):

    python tools/study_cost.py             # premise: per kind of cell, and the whole study
    python tools/study_cost.py --workers 2 # the wall time on that many workers (default: 2)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tools.scripts import load_script  # noqa: E402


def kind(spec) -> str:
    if spec.replica:
        return "A/A replica"
    if spec.method == "oracle":
        return "Oracle"
    return "FOGL-FedAvg" if spec.variant == "fogl" else "FedAvg"


def premise_seconds() -> tuple[dict[str, list[float]], list[str]]:
    """The kept cells' seconds per kind, and the labels of the study's cells not in the cache."""
    from fogl.config import Params
    from fogl.experiments.cache import CellCache
    from fogl.studies.premise import study_cells

    stage = load_script("studies/stages/premise.py")
    settings = stage.read_params(Params.load(ROOT / "params.yaml"))["settings"]
    cache = CellCache(settings, tuple(str(ROOT / d) for d in stage.DATA), 0.0)
    seconds: dict[str, list[float]] = {}
    missing = []
    for spec in study_cells(settings.seeds):
        kept = cache.load(spec, None)
        if kept is None:
            missing.append(spec.run_label)
        else:
            seconds.setdefault(kind(spec), []).append(kept.seconds)
    return seconds, missing


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="pool workers the study ran on")
    args = ap.parse_args()
    seconds, missing = premise_seconds()
    print("| cells | n | seconds each: mean (min-max) | total (min) |")
    print("|---|---|---|---|")
    for name, s in seconds.items():
        print(
            f"| {name} | {len(s)} | {sum(s) / len(s):.0f} ({min(s):.0f}-{max(s):.0f}) "
            f"| {sum(s) / 60:.1f} |"
        )
    total = sum(sum(s) for s in seconds.values()) / 60
    n = sum(len(s) for s in seconds.values())
    print(
        f"\npremise: {n} cells, {total:.0f} min of one worker's time, "
        f"{total / args.workers:.0f} min on {args.workers} workers"
    )
    if missing:
        print(
            f"{len(missing)} cells not in the cell cache (not run here, or other code): "
            + ", ".join(missing[:5])
            + (" ..." if len(missing) > 5 else ""),
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
