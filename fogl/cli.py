"""Helpers for the stage scripts in ``stages/``: progress bars, one clear line on bad input, and
a clean stop on SIGTERM / SIGINT / SIGHUP."""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable

from tqdm import tqdm

from .errors import FoglError, Terminated

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def progress(desc: str, unit: str = "round"):
    """A tqdm wrapper factory: ``progress("prepare", "img")(items)``."""
    return lambda items: tqdm(items, desc=desc, unit=unit, leave=False, mininterval=1.0)


def _terminate(signum, frame):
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
    no-op), and send it now if the parent is already gone."""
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
        signum = e.signum if isinstance(e, Terminated) else signal.SIGINT
        print(
            f"stopped by signal {signum}; this stage's partial outputs were removed",
            file=sys.stderr,
        )
        sys.exit(128 + signum)
