"""A repository script (a stage, a tool) imported as a module, its ``main`` not run: tests and
tools read a script's constants and ``read_params`` without running it."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def load_script(script: str | Path) -> ModuleType:
    """``script`` (a path from the repository root) as a module named after its file."""
    path = ROOT / script
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
