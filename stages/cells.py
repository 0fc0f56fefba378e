"""Stage `cells@<table>`: one table's cells (those no earlier table ran, see
fogl.experiments.paper.sweep_groups), once per seed, in a process pool (compute.workers
processes, one torch thread each) or as tasks on a Ray cluster (compute.backend: ray,
docs/cluster.md), each run logged to MLflow (tracking.uri). At the sweep budget, over its seeds.

Reads: sweep_budget, partition, model, train, regressors, fedprox, distill, server, fogl, pretrain,
compute, tracking   Writes: results/cells/<table>/cells.json, results/models/<table>/,
and each cell's wall time to results/timing/<table>.json (not a DVC output: the same params give
the same bytes in the outputs)
"""

import sys
from pathlib import Path

from fogl.cli import run
from fogl.compute import Backend, check_store_for
from fogl.config import Params
from fogl.data.prepared import PreparedRoot
from fogl.errors import ConfigError
from fogl.experiments.cache import CellCache
from fogl.experiments.cluster import RayCluster
from fogl.experiments.paper import sweep_groups
from fogl.experiments.pool import PoolJob, run_cells
from fogl.experiments.settings import Settings
from fogl.io import atomic_dir, write_json

PREPARED = PreparedRoot.of_budget("sweep")
TIMING = Path("results/timing")


def read_params(p: Params) -> dict:
    tracking = p.section("tracking")
    cfg = {
        "settings": Settings.from_params(p, "sweep"),
        "backend": Backend.from_params(p),
        "device": p.section("compute").get("device", str),
        "mlflow": tracking.get("mlflow", bool),
        "uri": tracking.get("uri", str),
        "max_model_mb": tracking.get("max_model_mb", float, low=0.0),
    }
    check_store_for(cfg["backend"], cfg["uri"], p.source)
    return cfg


def main() -> None:
    group = sys.argv[1]
    cfg = read_params(Params.load())
    groups = sweep_groups(cfg["settings"].seeds)  # every cell once per seed
    if group not in groups:
        raise ConfigError(f"unknown cell group {group!r}; known: {', '.join(groups)}")

    settings, backend, cluster = cfg["settings"], cfg["backend"], None
    if backend.name == "ray":
        cluster = RayCluster.join(backend, settings, cfg["device"])
        settings = cluster.settings
        print(f"cells@{group}: {cluster.describe()}", flush=True)
    # finished cells are kept across runs: a stopped or failed stage redoes only the rest
    cache = CellCache(settings, PREPARED.folders, cfg["max_model_mb"])

    def on_result(result):
        if cfg["mlflow"]:
            from fogl.tracking import log_cell

            files = [Path(f) for f in result.model_files]
            tags = {"cell_digest": cache.key(result.spec)}  # one run per cell, never duplicated
            log_cell(result, settings, f"cells@{group}", files, extra_tags=tags)

    if cfg["mlflow"]:
        from fogl.tracking import init_store, use_store

        use_store(cfg["uri"])
        init_store()  # once, before the pool: only this process writes to the store
    models_root, cells_root = Path("results/models") / group, Path("results/cells") / group
    with atomic_dir(models_root) as models, atomic_dir(cells_root) as out:
        job = PoolJob(
            "params.yaml",
            "sweep",
            str(PREPARED.cornell),
            str(PREPARED.jacquard),
            models_dir=str(models),
            max_model_mb=cfg["max_model_mb"],
            heldout_dir=str(PREPARED.heldout),
        )
        results = run_cells(
            groups[group], job, backend.workers, on_result, group, cache, cluster and cluster.run
        )
        records = [
            r.summary() | {"history": r.history, "fogl": r.fogl, "models_note": r.models_note}
            for r in results
        ]
        write_json(out / "cells.json", {"group": group, "cells": records})
    write_json(TIMING / f"{group}.json", {r.spec.run_label: round(r.seconds, 1) for r in results})
    total = sum(r.seconds for r in results)
    seeds = cfg["settings"].seeds
    mean = sum(r.accuracy for r in results) / len(results)
    print(
        f"cells@{group}: {len(results) // len(seeds)} cells x {len(seeds)} seeds, {total:.0f} s "
        f"of compute, mean accuracy {mean:.1f}%"
    )


if __name__ == "__main__":
    run(main)
