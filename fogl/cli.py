"""Helpers for the stage scripts in ``stages/``: progress bars and one clear line on bad input."""

from __future__ import annotations

import sys
from collections.abc import Callable

from tqdm import tqdm

from .errors import FoglError


def progress(desc: str, unit: str = "round"):
    """A tqdm wrapper factory: ``progress("prepare", "img")(items)``."""
    return lambda items: tqdm(items, desc=desc, unit=unit, leave=False, mininterval=1.0)


def run(main: Callable[[], None]) -> None:
    """Run a stage's ``main``; bad input ends with one clear line on stderr and exit status 2."""
    try:
        main()
    except FoglError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
