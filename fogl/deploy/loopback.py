"""A whole deployment on one machine: a SuperLink and one SuperNode per robot on 127.0.0.1, with
TLS and SuperNode authentication as across machines, and ``flwr run`` of the FOGL app. It is how
the tests and ``tools/deploy_loopback.py`` try a deployment, and a worked example of the
commands in the README ("Run on real robots").

Every process starts in its own session and :meth:`Loopback.stop` ends each one's group, so
nothing outlives the federation; no dependency is installed at run time (no network).
"""

from __future__ import annotations

import json
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from ..network import free_port
from .keys import write_node_key, write_tls

APP = Path(__file__).resolve().parents[2] / "deploy"  # the Flower app (its pyproject.toml)
BIN = Path(sys.executable).parent  # flower-superlink, flower-supernode, flwr
STOP_SECONDS = 10.0


class LoopbackError(RuntimeError):
    """A process of the federation did not start or answer."""


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(v)
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


class Loopback:
    """A SuperLink and SuperNodes under ``root`` (keys, logs, Flower's home)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.certs, self.logs = self.root / "certs", self.root / "logs"
        self.home = self.root / "flwr-home"
        for d in (self.certs, self.logs, self.home):
            d.mkdir(parents=True, exist_ok=True)
        self.port = free_port()
        self.superlink: subprocess.Popen | None = None
        self.supernodes: dict[str, subprocess.Popen] = {}
        # Flower's processes start their helpers (flower-superexec, flwr-clientapp) by name
        path = f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"
        self.env = dict(os.environ, FLWR_HOME=str(self.home), PYTHONUNBUFFERED="1", PATH=path)
        write_tls(self.certs, ["127.0.0.1"])
        (self.home / "config.toml").write_text(
            '[superlink]\ndefault = "loopback"\n\n[superlink.loopback]\n'
            f'address = "127.0.0.1:{self.port}"\n'
            f"root-certificates = {toml_value(self.certs / 'ca.crt')}\n"
        )

    # -- processes --------------------------------------------------------------------------
    def _start(self, name: str, cmd: list) -> subprocess.Popen:
        log = (self.logs / f"{name}.log").open("a")
        return subprocess.Popen(
            [str(c) for c in cmd],
            stdout=log,
            stderr=subprocess.STDOUT,
            env=self.env,
            cwd=self.root,
            start_new_session=True,
        )

    def start_superlink(self, timeout: float = 60.0) -> None:
        c = self.certs
        self.superlink = self._start(
            "superlink",
            [
                BIN / "flower-superlink",
                "--ssl-certfile",
                c / "server.pem",
                "--ssl-keyfile",
                c / "server.key",
                "--ssl-ca-certfile",
                c / "ca.crt",
                "--port",
                self.port,
                "--enable-supernode-auth",
                "--disable-runtime-dependency-installation",
            ],
        )
        end = time.monotonic() + timeout
        while True:  # up once its port answers
            if self.superlink.poll() is not None:
                raise LoopbackError(f"the SuperLink exited: see {self.logs / 'superlink.log'}")
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                return
            except OSError:
                if time.monotonic() > end:
                    raise LoopbackError(f"the SuperLink did not start in {timeout:.0f} s") from None
                time.sleep(0.5)

    def register(self, name: str) -> Path:
        """A key pair for SuperNode ``name``, its public key registered with the SuperLink."""
        private, public = write_node_key(self.certs, name)
        out = self.flwr(["supernode", "register", str(public), "loopback"], timeout=60)
        if out.returncode != 0:
            raise LoopbackError(f"registering {name} failed:\n{out.stdout}\n{out.stderr}")
        return private

    def start_supernode(self, name: str, data: str | Path, key: Path, retries: int = 0):
        """A SuperNode for the robot whose folder is ``data``, authenticating with ``key``."""
        cmd = [
            BIN / "flower-supernode",
            "--root-certificates",
            self.certs / "ca.crt",
            "--superlink",
            f"127.0.0.1:{self.port}",
            "--port",
            free_port(),
            "--auth-supernode-private-key",
            key,
            "--node-config",
            f"data={toml_value(data)}",
        ]
        if retries:
            cmd += ["--max-retries", retries]
        self.supernodes[name] = self._start(name, cmd)
        return self.supernodes[name]

    def kill(self, name: str) -> None:
        """Stop SuperNode ``name`` at once (SIGKILL: a machine that dies)."""
        _end_group(self.supernodes.pop(name), signal.SIGKILL)

    def flwr(self, args: list[str], timeout: float) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(BIN / "flwr"), *args],
            env=self.env,
            cwd=self.root,
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    def run(
        self, config: dict, timeout: float, on_line: Callable[[str], None] | None = None
    ) -> tuple[dict | None, str]:
        """``flwr run`` of the FOGL app with ``config`` (run config overrides; ``out`` names the
        result's folder), streaming its log until ``out/result.json`` appears, the run ends or
        ``timeout`` seconds pass: (the result or None, the log). Each log line goes to
        ``on_line`` as it arrives."""
        path = self.root / "run-config.toml"
        path.write_text("".join(f"{k} = {toml_value(v)}\n" for k, v in config.items()))
        result = Path(str(config["out"])) / "result.json"
        proc = subprocess.Popen(
            [str(BIN / "flwr"), "run", str(APP), "loopback", "--run-config", str(path), "--stream"],
            env=self.env,
            cwd=self.root,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        lines: queue.Queue[str] = queue.Queue()  # read beside the loop: the deadline holds
        reader = threading.Thread(target=_read_lines, args=(proc.stdout, lines), daemon=True)
        reader.start()
        log, end = [], time.monotonic() + timeout
        try:
            while not result.exists() and time.monotonic() < end:
                try:
                    line = lines.get(timeout=0.5)
                except queue.Empty:
                    if not reader.is_alive() and lines.empty():
                        break  # the run ended without a result
                    continue
                log.append(line)
                if on_line:
                    on_line(line)
        finally:
            _end_group(proc, signal.SIGKILL)
        return (json.loads(result.read_text()) if result.exists() else None), "".join(log)

    def stop(self) -> None:
        """End every process this federation started (SuperNodes first)."""
        for name in list(self.supernodes):
            _end_group(self.supernodes.pop(name), signal.SIGTERM)
        if self.superlink is not None:
            _end_group(self.superlink, signal.SIGTERM)
            self.superlink = None

    def __enter__(self) -> Loopback:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def _read_lines(stream, lines: queue.Queue) -> None:
    for line in stream:
        lines.put(line)


def _end_group(p: subprocess.Popen, sig: int) -> None:
    """Signal ``p``'s whole process group (its SuperExec and app processes too) and wait; what
    is still there after STOP_SECONDS is killed."""
    try:
        os.killpg(p.pid, sig)
        p.wait(timeout=STOP_SECONDS)
    except ProcessLookupError:
        return
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    p.wait()
