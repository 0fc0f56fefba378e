"""Helpers for the stage scripts in ``stages/``: progress bars, one clear line on bad input, and
a clean stop on SIGTERM / SIGINT / SIGHUP."""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from tqdm import tqdm

from .errors import FoglError, Terminated

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def progress(desc: str, unit: str = "round"):
    """A tqdm wrapper factory: ``progress("prepare", "img")(items)``."""
    return lambda items: tqdm(items, desc=desc, unit=unit, leave=False, mininterval=1.0)


_RECEIVED: list[int] = []  # the stopping signals received (some C extensions, Ray among them,
# turn the exception a handler raises into a bare KeyboardInterrupt on its way out)


def _terminate(signum, frame):
    _RECEIVED.append(signum)
    raise Terminated(signum)


def stop_on_signals() -> None:
    """SIGTERM and SIGHUP raise :class:`Terminated` (SIGINT raises KeyboardInterrupt already),
    so the stage unwinds: its pool stops, its atomic outputs are removed, its MLflow run ends
    as KILLED. The stage also stops when its parent (``dvc``) dies."""
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _terminate)
    die_with_parent()


def die_with_parent(sig: int = signal.SIGTERM) -> None:
    """Have the kernel send ``sig`` to this process when its parent exits (Linux; elsewhere a
    no-op), and send it now if the parent is already gone.

    A stage that ``dvc`` starts through a shell which does not ``exec`` its command (dash, the
    usual /bin/sh, keeps waiting as the stage's parent) would outlive a killed ``dvc``: the
    shell is the parent and lives on. Such ``sh -c`` wrappers are looked through, and a thread
    watches the first ancestor that is not one."""
    if not sys.platform.startswith("linux"):
        return
    spawner = multiprocessing.parent_process()  # a pool worker's parent, even if already gone
    parent = spawner.pid if spawner is not None else os.getppid()
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, sig, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the request took effect
        os.kill(os.getpid(), sig)
        return
    owner = parent
    while _is_shell_wrapper(owner) and (stat := proc_stat(owner)) is not None:
        owner = stat[0]
    if owner != parent and (stat := proc_stat(owner)) is not None:
        threading.Thread(target=_watch, args=(owner, stat[1], sig), daemon=True).start()


_SHELLS = {"sh", "dash", "bash", "zsh", "ksh", "mksh", "ash", "fish"}
_WATCH_INTERVAL_S = 0.5


def proc_stat(pid: int) -> tuple[int, int] | None:
    """(parent pid, start time in clock ticks) of a live process; None once it is gone or a
    zombie. The start time tells a process from a later one that reuses its pid."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return None if fields[0] in "ZX" else (int(fields[1]), int(fields[19]))


def _is_shell_wrapper(pid: int) -> bool:
    """Whether ``pid`` is a shell running a ``-c`` command line."""
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return False
    return Path(os.fsdecode(argv[0])).name.lstrip("-") in _SHELLS and b"-c" in argv[1:]


def _watch(pid: int, start: int, sig: int) -> None:
    while (stat := proc_stat(pid)) is not None and stat[1] == start:
        time.sleep(_WATCH_INTERVAL_S)
    # to the main thread, so that a blocking wait there is interrupted and its handler runs
    signal.pthread_kill(threading.main_thread().ident, sig)


def run(main: Callable[[], None]) -> None:
    """Run a stage's ``main``. Bad input ends with one clear line on stderr and exit status 2;
    a signal ends it cleanly with status 128 + the signal's number (130 for Ctrl-C)."""
    stop_on_signals()
    try:
        main()
    except FoglError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt as e:
        signum = e.signum if isinstance(e, Terminated) else (_RECEIVED or [signal.SIGINT])[0]
        print(
            f"stopped by signal {signum}; this stage's partial outputs were removed",
            file=sys.stderr,
        )
        sys.exit(128 + signum)
