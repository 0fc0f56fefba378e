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
