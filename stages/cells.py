"""Stage `cells@<group>`: one table's cells (those not run for an earlier table) (see fogl.tables.sweep_groups), run
in a process pool (compute.workers processes, one torch thread each), each logged to MLflow.

Reads: seed, partition, prepare.size_px, model, train, fedprox, distill, server, fogl, pretrain,
compute, tracking   Writes: results/cells/<group>.json, results/models/<group>/
"""

import sys
from pathlib import Path

from fogl.config import Params
from fogl.io import atomic_dir, write_json
from fogl.stage import run
from fogl.sweep import run_cells, settings_from
from fogl.tables import sweep_groups

CORNELL, JACQUARD = Path("data/prepared/cornell"), Path("data/prepared/jacquard")


def main() -> None:
    from fogl.errors import ConfigError

    group = sys.argv[1]
    groups = sweep_groups()
    if group not in groups:
        raise ConfigError(f"unknown cell group {group!r}; known: {', '.join(groups)}")
    params = Params.load()
    compute, tracking = params.section("compute"), params.section("tracking")
    workers = compute.get("workers", int, low=1)
    settings = settings_from("params.yaml")
    specs = groups[group]
    log = tracking.get("mlflow", bool)

    def on_result(result):
        if log:
            from fogl.tracking import log_cell

            log_cell(result, settings, stage=f"cells@{group}", model_files=[Path(f) for f in result.model_files])

    if log:
        from fogl.tracking import init_store

        init_store()  # once, before the pool: only this process writes to the store
    with atomic_dir(Path("results/models") / group) as models, atomic_dir(Path("results/cells") / group) as out:
        results = run_cells(specs, "params.yaml", CORNELL, JACQUARD, workers, on_result, desc=group, models_dir=models, max_model_mb=tracking.get("max_model_mb", float, low=0.0))
        write_json(out / "cells.json", {"group": group, "cells": [r.summary() | {"history": r.history, "fogl": r.fogl, "models_note": r.models_note} for r in results]})
    total = sum(r.seconds for r in results)
    print(f"cells@{group}: {len(results)} cells, {total:.0f} s of compute; " + ", ".join(f"{r.spec.method}{'/' + r.spec.variant if r.spec.variant != 'none' else ''} {r.accuracy:.1f}%" for r in results))


if __name__ == "__main__":
    run(main)
