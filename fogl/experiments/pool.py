"""Running many cells in a process pool (one torch thread each), longest first, with progress,
one summary line per cell, and each cell's final models saved beside its results."""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import multiprocessing.connection as mp_connection
import signal
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import torch
from tqdm import tqdm

from ..cli import die_with_parent
from ..compute import own_gpu
from ..data.prepared import PreparedRoot
from .cache import CellCache
from .run import Datasets, run_cell
from .settings import Settings
from .spec import CellResult, CellSpec, state_megabytes


@dataclass(frozen=True)
class PoolJob:
    """What every worker needs: the params (with overrides) and the budget, the prepared data,
    where to save the final models and the size cap on them."""

    params_path: str
    budget: str  # study | sweep
    cornell_dir: str
    jacquard_dir: str | None = None
    overrides: tuple = ()  # (dotted key, value) pairs applied to the params
    models_dir: str | None = None
    max_model_mb: float = 0.0
    heldout_dir: str | None = None  # the held-out views scored with the test split
    judged: bool = False  # FOGL's eliminations judged on the test set (Settings.judged)

    def settings(self) -> Settings:
        settings = Settings.load(self.params_path, dict(self.overrides), budget=self.budget)
        return settings.judged() if self.judged else settings


_WORKER: dict = {}


def _init(job: PoolJob) -> None:
    _WORKER["job"] = job
    _WORKER["settings"] = job.settings()
    _WORKER["data"] = Datasets.load(job.cornell_dir, job.jacquard_dir, job.heldout_dir)


def _worker_loop(conn, initializer, initargs, index: int) -> None:
    # Ctrl-C reaches the whole process group: the parent stops the pool; a worker whose parent
    # is killed outright gets SIGTERM from the kernel.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()
    own_gpu(index)  # on a GPU machine each worker owns one GPU
    failed = None
    try:
        if initializer is not None:
            initializer(*initargs)
    except Exception as err:  # the answer to every task
        failed = err
    while (task := conn.recv()) is not None:
        fn, arg = task
        try:
            if failed is not None:
                raise failed
            result = fn(arg)
        except Exception as err:
            _send_error(conn, err)
            continue
        conn.send((True, result))


def _send_error(conn, err: Exception) -> None:
    """Send ``err`` back whole (the parent re-raises it), or as text if it does not pickle."""
    trace = traceback.format_exc()
    try:
        conn.send((False, (err, trace)))
    except Exception:
        conn.send((False, (RuntimeError(f"{type(err).__name__}: {err}"), trace)))


class WorkerPool:
    """``workers`` spawned processes, each fed one task at a time over its own pipe, that never
    outlive the ``with`` block: on an error or an interruption (Ctrl-C, SIGTERM) they are killed
    at once. (multiprocessing.Pool's terminate can block forever on a worker that waits for a
    task while holding the shared task queue's lock; here no lock is shared.)"""

    def __init__(self, workers: int, initializer=None, initargs=()):
        ctx = mp.get_context("spawn")
        self._conns, self._procs = [], []
        for index in range(workers):
            parent, child = ctx.Pipe()
            proc = ctx.Process(
                target=_worker_loop, args=(child, initializer, initargs, index), daemon=True
            )
            proc.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(proc)

    @property
    def pids(self) -> list[int]:
        return [p.pid for p in self._procs]

    def imap_unordered(self, fn, items):
        """``fn(item)`` for every item, yielded as the workers finish them."""
        todo, idle, busy = iter(items), list(self._conns), set()
        while True:
            while idle and (item := next(todo, _DONE)) is not _DONE:
                conn = idle.pop()
                conn.send((fn, item))
                busy.add(conn)
            if not busy:
                return
            for conn in mp_connection.wait(list(busy)):
                try:
                    ok, value = conn.recv()
                except EOFError:
                    raise RuntimeError("a worker process died (out of memory?)") from None
                if not ok:
                    err, trace = value
                    raise err from RuntimeError(f"in the worker:\n{trace}")
                busy.discard(conn)
                idle.append(conn)
                yield value

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            for conn in self._conns:
                conn.send(None)
        else:
            for proc in self._procs:
                proc.kill()
        for proc in self._procs:
            proc.join()


_DONE = object()


STUDY: dict = {}  # in a study tool's worker: "params" (the params file) and "data" (Datasets)


def study_worker(params_path: str, prepared_dir: str) -> None:
    """Initialiser of a study tool's workers: the params file's path and the pipeline's prepared
    sets (``<prepared_dir>/{cornell,jacquard,cornell-heldout}``), in :data:`STUDY`."""
    root = Path(prepared_dir)
    STUDY["params"] = params_path
    STUDY["data"] = Datasets.load(root / "cornell", root / "jacquard", root / "cornell-heldout")


def run_study(
    fn, tasks: Sequence, workers: int, desc: str, repo: Path, budget: str
) -> tuple[dict, float]:
    """:func:`study_results` on workers holding ``repo``'s params and its data prepared at
    ``budget`` (:func:`study_worker`), and the minutes it took."""
    t0 = time.perf_counter()
    args = (str(repo / "params.yaml"), str(repo / PreparedRoot.of_budget(budget).path))
    results = study_results(fn, tasks, workers, study_worker, args, desc)
    return results, (time.perf_counter() - t0) / 60


def study_results(fn, tasks: Sequence, workers: int, initializer, initargs, desc: str) -> dict:
    """``{task: value}`` for ``fn(task) -> (task, value)`` over ``tasks`` on a pool of
    ``workers`` processes, with a progress bar (the study tools' loop)."""
    from tqdm import tqdm

    results = {}
    with WorkerPool(workers, initializer, initargs) as pool:
        with tqdm(total=len(tasks), desc=desc, unit="run") as bar:
            for task, value in pool.imap_unordered(fn, tasks):
                results[task] = value
                bar.update()
    return results


def _run(spec: CellSpec) -> CellResult:
    job = _WORKER["job"]
    result = run_cell(spec, _WORKER["settings"], _WORKER["data"])
    result.model_files = save_models(result, job.models_dir, job.max_model_mb)
    result.states = []  # the weights travel as files, not through the pipe
    return result


def _indexed(item):
    i, spec = item
    return i, _run(spec)


def save_models(result: CellResult, models_dir: str | None, max_model_mb: float) -> list[str]:
    """Write the cell's final state dicts (``<cell>__model<k>.pt``) unless they exceed the cap."""
    if not models_dir or not result.states:
        return []
    size = state_megabytes(result.states)
    if size > max_model_mb:
        result.models_note = (
            f"final models not saved: {size:.0f} MB > tracking.max_model_mb = {max_model_mb:g}"
        )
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


def summary_line(res: CellResult) -> str:
    line = f"{res.spec.run_label}: {res.accuracy:.2f}% in {res.seconds:.0f}s"
    if res.fogl:
        f = res.fogl
        line += (
            f", Step 1 {f['step1_rounds']} rounds, {len(f['clusters'])} clusters, "
            f"eliminated {f['eliminated']}"
        )
    return line


# (specs, order, job) -> (i, result of specs[i]) for each i of order as it finishes, elsewhere
Runner = Callable[[Sequence[CellSpec], list[int], PoolJob], Iterator[tuple[int, CellResult]]]


def run_cells(
    specs: Sequence[CellSpec],
    job: PoolJob,
    workers: int,
    on_result: Callable[[CellResult], None] | None = None,
    desc: str = "cells",
    cache: CellCache | None = None,
    elsewhere: Runner | None = None,
) -> list[CellResult]:
    """Run ``specs`` in ``workers`` processes, or ``elsewhere`` (on a Ray cluster:
    fogl.experiments.cluster.RayCluster.run); results come back in the order of ``specs``.

    ``on_result`` sees each result as it arrives (logging). One summary line per cell is printed
    as it finishes. With a ``cache``, cells it holds are taken from it (their models copied into
    ``job.models_dir``) and every cell that finishes is kept in it at once, so a run stopped
    half-way loses only the cells that were running."""
    # Check the settings here: a pool whose initializer raises respawns its workers forever.
    job.settings()
    results: dict[int, CellResult] = {}
    bar = tqdm(total=len(specs), desc=desc, unit="cell", mininterval=2.0)

    def done(i: int, res: CellResult, kept: bool = False) -> None:
        if cache is not None and not kept:
            cache.store(res)
        results[i] = res
        bar.write(summary_line(res) + (" (kept from an earlier run)" if kept else ""))
        bar.update()
        if on_result:
            on_result(res)

    order = longest_first(specs)
    if cache is not None:
        for i in order:
            res = cache.load(specs[i], job.models_dir)
            if res is not None:
                done(i, res, kept=True)
        order = [i for i in order if i not in results]
    if order and elsewhere is not None:
        with contextlib.closing(elsewhere(specs, order, job)) as finished:
            for i, res in finished:  # closed on an interruption: the cluster's tasks cancelled
                done(i, res)
    elif order and (workers <= 1 or len(order) <= 1):
        _init(job)
        for i in order:
            done(i, _run(specs[i]))
    elif order:
        with WorkerPool(min(workers, len(order)), _init, (job,)) as pool:
            for i, res in pool.imap_unordered(_indexed, [(i, specs[i]) for i in order]):
                done(i, res)
    bar.close()
    return [results[i] for i in range(len(specs))]
