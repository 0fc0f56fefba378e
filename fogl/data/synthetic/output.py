"""Writing the datasets: render-and-write jobs in worker processes, and output folder helpers."""

from __future__ import annotations

import multiprocessing as mp
from pathlib import Path


def parallel_map(fn, jobs: list, workers: int, progress=None) -> None:
    """Run ``fn`` over ``jobs`` in ``workers`` processes (each job writes its own files)."""
    if workers <= 1:
        for job in progress(jobs) if progress else jobs:
            fn(job)
        return
    with mp.get_context("spawn").Pool(workers) as pool:
        results = pool.imap_unordered(fn, jobs, chunksize=8)
        for _ in progress(results) if progress else results:
            pass


def directory_size_bytes(path: str | Path) -> int:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())
