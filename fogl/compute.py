"""Where a run's tensors live: the compute device (``compute.device``).

A cell's data, model and states are put on the device once, when its environment is built;
batches are index views of tensors already there. Decoding grasps and the metric run on the CPU
(NumPy), so model outputs come back to it there and only there.
"""

from __future__ import annotations

import os

import torch

from .errors import ConfigError

DEVICES = ("auto", "cpu", "cuda")


def resolve_device(name: str, key: str = "compute.device") -> torch.device:
    """``auto``: CUDA where this process sees a GPU, else the CPU; ``cuda`` without one is an
    error that names ``key``."""
    if name not in DEVICES:
        raise ConfigError(f"{key} = {name!r}: expected one of {', '.join(DEVICES)}")
    cuda = torch.cuda.is_available()
    if name == "cuda" and not cuda:
        raise ConfigError(f"{key} = 'cuda', but this process sees no CUDA device")
    return torch.device("cuda" if name == "cuda" or (name == "auto" and cuda) else "cpu")


def deterministic_cuda() -> None:
    """The same seed gives the same numbers on the same GPU: deterministic kernels only, and the
    cuBLAS workspace setting they need (read when cuBLAS first starts, so set before any CUDA
    work of the process; an existing setting is kept)."""
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
    torch.use_deterministic_algorithms(True)
    torch.backends.cudnn.benchmark = False


MAX_CPU_WORKERS = 8  # each worker holds the prepared data and a cell: ~1.5 GB at the default


def gpu_ids() -> list[str]:
    """The GPUs this process may use, as CUDA_VISIBLE_DEVICES names them (none on a CPU
    machine). Counted without starting CUDA, so spawned workers can still pick theirs."""
    visible = os.environ.get("CUDA_VISIBLE_DEVICES")
    if visible is not None:
        return [g for g in visible.split(",") if g.strip() and g.strip() != "-1"]
    return [str(k) for k in range(torch.cuda.device_count())]


def pool_workers(value, key: str = "compute.workers") -> int:
    """``compute.workers``: a count, or ``auto``: one worker per GPU on a GPU machine, else one
    per CPU core this process may use (at most MAX_CPU_WORKERS)."""
    if value == "auto":
        gpus = gpu_ids()
        return len(gpus) if gpus else max(1, min(len(os.sched_getaffinity(0)), MAX_CPU_WORKERS))
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"{key} = {value!r}: expected a positive integer or 'auto'")
    return value


def own_gpu(worker: int) -> None:
    """In pool worker ``worker``, before any CUDA work: see only its GPU (round robin), which
    it then addresses as cuda:0."""
    gpus = gpu_ids()
    if gpus:
        os.environ["CUDA_VISIBLE_DEVICES"] = gpus[worker % len(gpus)]
