"""Table cells as tasks on a running Ray cluster (``compute.backend: ray``).

The stage process is a Ray driver on the head: it connects to the cluster (it never starts one),
puts the prepared data into the object store once, submits one task per cell (longest first, as
the local pool takes them) and writes everything DVC sees (the cell cache, the models, the
stage's outputs) itself, as the local pool's parent does. A task returns its cell's result and
its model files' bytes, saved on the node exactly as the local pool saves them, so the two
backends write the same bytes. The head's ``fogl`` package travels with the tasks (a runtime
environment), so every node runs the code the cell cache's key was computed from.

A node lost mid-run costs only its running cells: Ray runs them again on the nodes left
(``RETRIES``). An interruption (Ctrl-C, SIGTERM) cancels every task of the stage.
"""

from __future__ import annotations

import os
import pickle
import signal
import socket
import tempfile
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import replace
from pathlib import Path

from ..compute import Backend, ray_host_port
from ..errors import ConfigError, FoglError
from .cache import PACKAGE
from .pool import PoolJob, save_models
from .run import Datasets, run_cell
from .settings import Settings
from .spec import CellResult, CellSpec

CONNECT_TIMEOUT_S = 10.0  # a head that does not accept a connection by then is unreachable
TASK_NAME = "cell "  # + the cell's label: the task's name, also its worker's process title
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
RETRIES = 3  # further runs of a cell lost with its node (Ray's task retries)


class ClusterUnreachable(ConfigError):
    """No Ray head answers at ``compute.ray_address``."""


class NodeFault(RuntimeError):
    """A cell's node failed under it (not the cell's own error): Ray runs the cell again."""


class RayCluster:
    """The Ray cluster at ``compute.ray_address``, joined as its driver (:meth:`join`), and the
    cells' settings there."""

    def __init__(self, settings: Settings, address: str = "auto"):
        self.settings = settings
        self.address = address

    def describe(self) -> str:
        """One line: where, how many nodes, CPUs and GPUs, and the cells' device."""
        import ray

        nodes = sum(1 for n in ray.nodes() if n.get("Alive"))
        res = ray.cluster_resources()
        return (
            f"on the Ray cluster at {self.address}: {nodes} nodes, {res.get('CPU', 0):g} CPUs, "
            f"{res.get('GPU', 0):g} GPUs; cells on {self.settings.device}"
        )

    @classmethod
    def join(cls, backend: Backend, settings: Settings, requested_device: str) -> RayCluster:
        """Connect, shipping this ``fogl``. ``compute.device: auto`` (``requested_device``)
        means CUDA where the cluster has GPUs (the head that resolved ``settings`` may have
        none), else the CPU."""
        try:
            import ray
        except ModuleNotFoundError:
            raise ConfigError(
                "compute.backend = 'ray' needs Ray on this machine: pip install -e '.[cluster]'"
            ) from None
        if not ray.is_initialized():
            _connect(backend.ray_address)
        if requested_device == "auto":
            gpus = ray.cluster_resources().get("GPU", 0)
            settings = replace(settings, device="cuda" if gpus > 0 else "cpu")
        return cls(settings, backend.ray_address)

    def run(
        self, specs: Sequence[CellSpec], order: Sequence[int], job: PoolJob
    ) -> Iterator[tuple[int, CellResult]]:
        """``(i, result of specs[i])`` for every i of ``order``, as the cluster finishes them,
        the model files written into ``job.models_dir``; submitted in ``order`` (longest
        first). Closing it early (an error, an interruption) cancels the tasks left."""
        import ray

        data = Datasets.load(job.cornell_dir, job.jacquard_dir, job.heldout_dir)
        box = [ray.put(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))]
        settings = self.settings
        need = {"num_cpus": settings.torch_threads}
        if settings.device == "cuda":
            need["num_gpus"] = 1
        task = ray.remote(
            # a node lost under a running cell: Ray runs it again elsewhere; an error in the
            # cell's own code is final, the node's store failing under a cell is the node's
            max_retries=RETRIES,
            retry_exceptions=[NodeFault, ray.exceptions.RayError],
            # Ray's default for a GPU task is a fresh worker process a task; kept, a worker
            # keeps the prepared data and its pretrained start models, as a local worker does
            max_calls=0,
            **need,
        )(_cell_task)
        models = (job.max_model_mb, job.models_dir is not None)
        pending = {
            task.options(name=f"{TASK_NAME}{specs[i].run_label}").remote(
                specs[i], settings, box, models
            ): i
            for i in order
        }
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                i = pending.pop(ready[0])
                try:
                    result, blobs = ray.get(ready[0])
                except ray.exceptions.RayTaskError as err:
                    if isinstance(err.cause, FoglError):  # bad input: its one line, as locally
                        raise err.cause from None
                    raise  # anything else with the node's traceback
                result.model_files = _write(blobs, job.models_dir)
                yield i, result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)


def _connect(address: str) -> None:
    import ray

    where = f"compute.ray_address = {address!r}"
    behind = os.environ.get("RAY_ADDRESS", "auto") if address == "auto" else address
    if behind == "local":  # ray.init would start a cluster of its own
        raise ConfigError(f"{where} with RAY_ADDRESS = 'local': the stage joins a running cluster")
    if behind != "auto":
        where += "" if behind == address else f" (RAY_ADDRESS = {behind!r})"
        host, port = ray_host_port(
            behind, "RAY_ADDRESS" if address == "auto" else "compute.ray_address"
        )
        try:  # fail fast: ray.init waits about a minute on a head that is not there
            socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S).close()
        except OSError as err:
            raise ClusterUnreachable(
                f"{where}: no Ray head answers at {host}:{port} ({err}); start one with "
                f"`ray start --head --port {port}` or point compute.ray_address at it"
            ) from None
    # Ray's note on a default it will change (GPUs hidden from tasks that ask for none): the
    # cells name their device, so either default runs them alike
    warnings.filterwarnings("ignore", "Tip: In future versions of Ray", FutureWarning)
    # Ray's core worker installs its own handlers (SIGTERM: a stack dump and abort); the
    # stage's own (a clean stop, its partial outputs removed, its tasks cancelled) are put back
    handlers = {sig: signal.getsignal(sig) for sig in STOP_SIGNALS}
    try:
        ray.init(
            address=address,
            runtime_env={"py_modules": [str(PACKAGE)]},
            log_to_driver=False,  # a cell's output stays in its node's logs; one line a cell here
            logging_level="ERROR",
        )
    except ConnectionError as err:
        raise ClusterUnreachable(f"{where}: could not join a Ray cluster ({err})") from None
    finally:
        for sig, handler in handlers.items():
            if handler is not None:
                signal.signal(sig, handler)


_NODE: dict = {}  # in a Ray worker process: the prepared data of the stage it last ran a cell of


def _datasets(box: list) -> Datasets:
    """The stage's prepared data, unpickled once per worker process (writable arrays, as the
    local pool's workers load them). ``box``: [ObjectRef], so Ray does not fetch it per task."""
    import ray

    ref = box[0]
    if _NODE.get("ref") != ref.hex():
        try:
            blob = ray.get(ref)
        except OSError as err:  # the node's object store went away (its raylet died)
            raise NodeFault(f"fetching the prepared data: {err}") from err
        _NODE["data"] = pickle.loads(blob)
        _NODE["ref"] = ref.hex()
    return _NODE["data"]


def _cell_task(spec: CellSpec, settings: Settings, box: list, models: tuple[float, bool]):
    """One cell on a node: its result (without weights) and, where the stage keeps models
    (``models``: the size cap, whether to keep them), its model files as (name, bytes)."""
    max_model_mb, keep = models
    result = run_cell(spec, settings, _datasets(box))
    blobs = []
    if keep:
        with tempfile.TemporaryDirectory() as tmp:
            files = save_models(result, tmp, max_model_mb)
            blobs = [(Path(f).name, Path(f).read_bytes()) for f in files]
    result.states = []
    return result, blobs


def _write(blobs: list[tuple[str, bytes]], models_dir: str | None) -> list[str]:
    if not blobs:
        return []
    out = Path(models_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name, blob in blobs:
        (out / name).write_bytes(blob)
        files.append(str(out / name))
    return files
