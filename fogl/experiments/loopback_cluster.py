"""A Ray cluster on this machine's loopback: a head and further nodes, each ``ray start --block``
in its own session with one CPU, and every process gone on :meth:`LoopbackCluster.close`. It is
how the tests and ``benchmarks/cluster_overhead.py`` try ``compute.backend: ray``, and a worked
example of the commands in docs/cluster.md. It also finds a node's raylet and the worker
processes running cells (Ray names them ``ray::cell <cell>`` while they run one)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..cli import proc_stat
from ..network import free_port
from .cluster import TASK_NAME

# a node's share of memory for Ray's object store (its default is 30% of RAM, in /dev/shm,
# which a container may keep small); the tiny pipeline's prepared data are a few MB
OBJECT_STORE_BYTES = 256 * 2**20
TASK_TITLE = f"ray::{TASK_NAME}"  # a Ray worker process's title while it runs a cell


def _pids() -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()]


def descendants(pid: int) -> list[int]:
    """Every live process below ``pid`` (children, theirs, ...)."""
    below: dict[int, list[int]] = {}
    for p in _pids():
        if (stat := proc_stat(p)) is not None:
            below.setdefault(stat[0], []).append(p)
    todo, out = [pid], []
    while todo:
        kids = below.get(todo.pop(), [])
        out += kids
        todo += kids
    return out


def _title(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


class LoopbackCluster:
    """A Ray cluster on 127.0.0.1: a head and ``nodes - 1`` further nodes of ``cpus`` CPUs each,
    every one a ``ray start --block`` in its own session; its own temporary folder (short: Ray's
    socket paths are limited). Use it as a context manager, or call :meth:`close`."""

    START_S = 60.0  # a node whose raylet does not run by then failed to start

    def __init__(self, nodes: int = 2, cpus: int = 1):
        self.tmp = Path(tempfile.mkdtemp(prefix="fogl-ray-", dir="/tmp"))
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.cpus = cpus
        self.nodes: list[subprocess.Popen] = []
        self.env = dict(os.environ) | {"RAY_TMPDIR": str(self.tmp), "RAY_USAGE_STATS_ENABLED": "0"}
        try:
            self._start(["--head", "--port", str(self.port), "--include-dashboard", "false"])
            for _ in range(nodes - 1):
                self.add_node()
        except BaseException:
            self.close()
            raise

    def _start(self, args: list[str]) -> subprocess.Popen:
        ray = Path(sys.executable).parent / "ray"
        cmd = [str(ray), "start", "--block", "--num-cpus", str(self.cpus)]
        cmd += ["--object-store-memory", str(OBJECT_STORE_BYTES)]
        node = subprocess.Popen(
            [*cmd, "--node-ip-address", "127.0.0.1", *args],
            env=self.env,
            start_new_session=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        self.nodes.append(node)
        deadline = time.monotonic() + self.START_S
        while self.raylet(node) is None:
            if node.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"`ray start {' '.join(args)}` did not start a node")
            time.sleep(0.2)
        return node

    def add_node(self) -> subprocess.Popen:
        """A further node, once its raylet runs and the head has had a moment to see it."""
        node = self._start(["--address", self.address])
        time.sleep(2)
        return node

    @staticmethod
    def raylet(node: subprocess.Popen) -> int | None:
        """The pid of ``node``'s raylet (killing it loses the node); None until it runs."""
        return next((p for p in descendants(node.pid) if "raylet/raylet" in _title(p)), None)

    def running_cells(self, node: subprocess.Popen | None = None) -> list[int]:
        """The worker processes running a cell now: on ``node``, or anywhere in the cluster."""
        nodes = self.nodes if node is None else [node]
        return [p for n in nodes for p in descendants(n.pid) if _title(p).startswith(TASK_TITLE)]

    def close(self) -> None:
        for node in self.nodes:
            try:
                os.killpg(node.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            node.wait()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> LoopbackCluster:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
