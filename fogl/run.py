"""Run chosen cells from the command line and write their summary and learning curves.

    python -m fogl.run oracle@0 fedavg@0 fedavg@1.0 --out reports/simulator

A cell is ``[fogl-|fogl-l-]<method>@<r>`` with r = 0 for IID; ``--scenario``, ``--backbone`` and
``--init`` apply to all cells. Uses params.yaml and the prepared data of the pipeline.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .cells import CellSpec
from .io import write_json
from .plots import learning_curves
from .sweep import run_cells


def parse_cell(text: str, scenario: str, backbone: str, init: str) -> CellSpec:
    name, _, r = text.partition("@")
    variant = "none"
    for prefix in ("fogl-l-", "fogl-"):
        if name.startswith(prefix):
            variant, name = prefix[:-1], name[len(prefix) :]
            break
    return CellSpec(name, float(r or 0), variant, scenario, backbone, init)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cells", nargs="+")
    ap.add_argument("--scenario", default="none")
    ap.add_argument("--backbone", default="grconvnet")
    ap.add_argument("--init", default="scratch")
    ap.add_argument("--params", default="params.yaml")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="reports/simulator")
    args = ap.parse_args(argv)
    specs = [parse_cell(c, args.scenario, args.backbone, args.init) for c in args.cells]
    results = run_cells(specs, args.params, "data/prepared/cornell", "data/prepared/jacquard", args.workers)
    out = Path(args.out)
    write_json(out / "cells.json", {"cells": [r.summary() | {"history": r.history} for r in results]})
    learning_curves({r.spec.label: r.history for r in results}, out / "learning_curves.png", title=", ".join(args.cells))
    for r in results:
        print(json.dumps(r.summary()))


if __name__ == "__main__":
    main()
