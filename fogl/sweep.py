"""Running many cells in a process pool (one torch thread each), with progress and summaries."""

from __future__ import annotations

import multiprocessing as mp
from pathlib import Path
from typing import Callable, Sequence

from tqdm import tqdm

from .cells import CellResult, CellSpec, run_cell
from .config import Params, Settings
from .data.prepared import PreparedDataset, load_prepared

_WORKER: dict = {}


def load_inputs(cornell_dir: str | Path, jacquard_dir: str | Path | None) -> tuple[PreparedDataset, PreparedDataset | None]:
    cornell = load_prepared(cornell_dir)
    jacquard = load_prepared(jacquard_dir) if jacquard_dir and Path(jacquard_dir).exists() else None
    return cornell, jacquard


def _init(params_path: str, cornell_dir: str, jacquard_dir: str | None, overrides: dict, models_dir: str | None, max_model_mb: float) -> None:
    _WORKER["settings"] = settings_from(params_path, overrides)
    _WORKER["data"] = load_inputs(cornell_dir, jacquard_dir)
    _WORKER["models_dir"] = models_dir
    _WORKER["max_model_mb"] = max_model_mb


def _run(spec: CellSpec) -> CellResult:
    result = run_cell(spec, _WORKER["settings"], *_WORKER["data"])
    result.model_files = save_models(result, _WORKER["models_dir"], _WORKER["max_model_mb"])
    result.states = []  # the weights travel as files, not through the pipe
    return result


def save_models(result: CellResult, models_dir: str | None, max_model_mb: float) -> list[str]:
    """Write the cell's final state dicts (``<cell>__model<k>.pt``) unless they exceed the cap."""
    import torch

    from .cells import state_megabytes

    if not models_dir or not result.states:
        return []
    size = state_megabytes(result.states)
    if size > max_model_mb:
        result.models_note = f"final models not saved: {size:.0f} MB > tracking.max_model_mb = {max_model_mb:g}"
        return []
    out = Path(models_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for k, state in enumerate(result.states):
        f = out / f"{result.spec.key}__model{k}.pt"
        torch.save(state, f)
        files.append(str(f))
    return files


# Relative wall time of a cell, measured on the default scale (results/cells/*/cells.json,
# "seconds"): a plain GR-ConvNet FedAvg cell is 1. Only the order of the work depends on it.
_BACKBONE_COST = {"grconvnet": 1.0, "alexnet": 1.0, "resnet50": 2.5}
_METHOD_COST = {"ensemble": 2.2, "oracle": 1.6, "feddistill": 1.3, "feddf": 1.3}


def relative_cost(spec: CellSpec) -> float:
    """Rough wall time of ``spec`` relative to a plain FedAvg cell (for scheduling only)."""
    cost = _BACKBONE_COST.get(spec.backbone, 1.0) * _METHOD_COST.get(spec.method, 1.0)
    if spec.variant != "none":
        cost *= 1.15  # Step 1's cross-evaluation
    if spec.init != "scratch":
        cost += 1.0  # the worker's first such cell pretrains the start model
    return cost


def longest_first(specs: Sequence[CellSpec]) -> list[int]:
    """Indices of ``specs`` in descending relative cost (ties keep their order): with a pool
    of k workers the last cells to start are the short ones, so no worker waits long on the
    final cell (longest-processing-time-first scheduling)."""
    return sorted(range(len(specs)), key=lambda i: -relative_cost(specs[i]))


def settings_from(params_path: str | Path, overrides: dict | None = None) -> Settings:
    p = Params.load(params_path)
    if overrides:
        for dotted, value in overrides.items():
            node = p.data
            keys = dotted.split(".")
            for k in keys[:-1]:
                node = node[k]
            node[keys[-1]] = value
    return Settings.from_params(p)


def run_cells(
    specs: Sequence[CellSpec],
    params_path: str | Path,
    cornell_dir: str | Path,
    jacquard_dir: str | Path | None,
    workers: int,
    on_result: Callable[[CellResult], None] | None = None,
    overrides: dict | None = None,
    desc: str = "cells",
    models_dir: str | Path | None = None,
    max_model_mb: float = 0.0,
) -> list[CellResult]:
    """Run ``specs`` in ``workers`` processes; results come back in the order of ``specs``.

    ``on_result`` sees each result as it arrives (logging, summaries). One summary line per cell
    is printed as it finishes."""
    # Check the settings here: a pool whose initializer raises respawns its workers forever.
    settings_from(params_path, overrides)
    args = (str(params_path), str(cornell_dir), str(jacquard_dir) if jacquard_dir else None, overrides or {}, str(models_dir) if models_dir else None, max_model_mb)
    results: dict[int, CellResult] = {}
    bar = tqdm(total=len(specs), desc=desc, unit="cell", mininterval=2.0)

    def done(i: int, res: CellResult) -> None:
        results[i] = res
        bar.write(f"{res.spec.label}: {res.accuracy:.2f}% in {res.seconds:.0f}s" + (f", Step 1 {res.fogl['step1_rounds']} rounds, {len(res.fogl['clusters'])} clusters, eliminated {res.fogl['eliminated']}" if res.fogl else ""))
        bar.update()
        if on_result:
            on_result(res)

    order = longest_first(specs)
    if workers <= 1 or len(specs) <= 1:
        _init(*args)
        for i in order:
            done(i, _run(specs[i]))
    else:
        with mp.get_context("spawn").Pool(min(workers, len(specs)), initializer=_init, initargs=args) as pool:
            for i, res in pool.imap_unordered(_indexed, [(i, specs[i]) for i in order]):
                done(i, res)
    bar.close()
    return [results[i] for i in range(len(specs))]


def _indexed(item):
    i, spec = item
    return i, _run(spec)
