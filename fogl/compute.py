"""Where a run's tensors live: the compute device (``compute.device``).

A cell's data, model and states are put on the device once, when its environment is built;
batches are index views of tensors already there. Decoding grasps and the metric run on the CPU
(NumPy), so model outputs come back to it there and only there.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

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


BACKENDS = ("local", "ray")
LOOPBACK = ("127.0.0.1", "localhost", "::1")


@dataclass(frozen=True)
class Backend:
    """Where a table stage runs its cells (the ``compute`` section)."""

    name: str = "local"  # local: a process pool on this machine | ray: tasks on a Ray cluster
    workers: int = 1  # local: processes side by side (compute.workers)
    ray_address: str = "auto"  # ray: "auto" (the cluster this machine is a node of) or host:port

    @classmethod
    def from_params(cls, p) -> Backend:
        """``p``: the params (fogl.config.Params); a bad value names its key."""
        c = p.section("compute")
        name = c.get("backend", str, choices=BACKENDS)
        address = c.get("ray_address", str)
        if address != "auto":
            ray_host_port(address, f"{p.source}: compute.ray_address")
        return cls(
            name, pool_workers(c.get("workers", object), f"{p.source}: compute.workers"), address
        )

    @property
    def remote(self) -> bool:
        """A Ray head on another machine (an address whose host is not this machine's loopback)."""
        return (
            self.name == "ray"
            and self.ray_address != "auto"
            and (ray_host_port(self.ray_address)[0] not in LOOPBACK)
        )


def ray_host_port(address: str, key: str = "compute.ray_address") -> tuple[str, int]:
    """``host:port`` split, or an error naming ``key``."""
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"{key} = {address!r}: expected 'auto' or host:port (e.g. head:6379)")
    return host.strip("[]"), int(port)


def file_store(uri: str) -> bool:
    """Whether ``uri`` is a store in this machine's files ("" is the repository's sqlite file);
    an MLflow server (http, https) or a database server is not."""
    uri = uri or os.environ.get("MLFLOW_TRACKING_URI", "")
    if uri.startswith("databricks"):  # "databricks", "databricks://profile", "databricks-uc"
        return False
    scheme = uri.split(":", 1)[0] if "://" in uri or uri.startswith("sqlite:") else ""
    return scheme in ("", "sqlite", "file")


def check_store_for(backend, uri: str, source: str) -> None:
    """Runs of a cluster whose head is another machine go to a tracking server, which every
    machine of it can reach: a file store there would hold runs only on the machine that ran
    the stage. ``backend``: fogl.compute.Backend; ``uri``: tracking.uri."""
    if backend.remote and file_store(uri):
        raise ConfigError(
            f"{source}: compute.backend = 'ray' with compute.ray_address = "
            f"{backend.ray_address!r} (another machine) needs tracking.uri to name an MLflow "
            f"server (e.g. http://head:5000, started with `mlflow server`), not a file store "
            f"(tracking.uri = {uri!r})"
        )
