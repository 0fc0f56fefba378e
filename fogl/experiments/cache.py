"""Finished cells kept across runs: a table stage that was stopped, crashed or is run again redoes
only the cells that did not finish, and writes the same bytes as an uninterrupted run.

An entry is keyed by a digest of everything a cell's result depends on: its spec, the settings
(every param a cell reads), the bytes of the prepared data, the source of the ``fogl`` package,
the torch version and the model-size cap. Any change to one of them is a different key, so the
cache cannot serve a result for changed code, params or data; entries of old keys are simply
never read again (delete ``.fogl-cache/`` to reclaim the space). An entry is written atomically
(``record.json`` and the cell's model files), so a kill leaves either a whole entry or none.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from dataclasses import asdict
from pathlib import Path

import torch

from ..io import atomic_dir, write_json
from .settings import Settings
from .spec import CellResult, CellSpec

CACHE_DIR = Path(".fogl-cache") / "cells"
PACKAGE = Path(__file__).resolve().parents[1]  # the fogl package


def tree_digest(*roots: str | Path) -> str:
    """SHA-256 of the files under ``roots`` (relative paths and bytes; byte-code caches left
    out). A missing root counts as empty."""
    h = hashlib.sha256()
    for root in map(Path, roots):
        files = sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
        for p in files:
            h.update(str(p.relative_to(root)).encode() + b"\0")
            h.update(hashlib.sha256(p.read_bytes()).digest())
        h.update(b"\1")
    return h.hexdigest()


class CellCache:
    """Finished cells under ``root``, for one context (settings, data, code)."""

    def __init__(
        self,
        settings: Settings,
        data_dirs: tuple[str | Path, ...],
        max_model_mb: float,
        root: str | Path = CACHE_DIR,
        code_dirs: tuple[str | Path, ...] = (PACKAGE,),
    ):
        self.root = Path(root)
        context = {
            "settings": asdict(settings),
            "data": tree_digest(*data_dirs),
            "code": tree_digest(*code_dirs),
            "torch": torch.__version__,
            "max_model_mb": max_model_mb,
        }
        self._context = hashlib.sha256(
            json.dumps(context, sort_keys=True, default=str).encode()
        ).hexdigest()

    def key(self, spec: CellSpec) -> str:
        return hashlib.sha256(f"{self._context}|{spec.run_label}".encode()).hexdigest()[:32]

    def load(self, spec: CellSpec, models_dir: str | Path | None) -> CellResult | None:
        """The kept result of ``spec`` (its model files copied into ``models_dir``), or None."""
        entry = self.root / self.key(spec)
        record_file = entry / "record.json"
        if not record_file.is_file():
            return None
        rec = json.loads(record_file.read_text())
        files = []
        if rec["models"] and models_dir is not None:
            Path(models_dir).mkdir(parents=True, exist_ok=True)
            for name in rec["models"]:
                files.append(str(shutil.copy2(entry / name, Path(models_dir) / name)))
        return CellResult(
            spec,
            rec["accuracy"],
            rec["history"],
            rec["seconds"],
            rec["bytes_down"],
            rec["bytes_up"],
            rec["fogl"],
            model_files=files,
            models_note=rec["models_note"],
            n_test=rec["n_test"],
            start_accuracy=rec["start_accuracy"],
        )

    def store(self, result: CellResult) -> None:
        """Keep a finished cell (its record and the model files the pool saved)."""
        with atomic_dir(self.root / self.key(result.spec)) as tmp:
            for f in result.model_files:
                shutil.copy2(f, tmp / Path(f).name)
            write_json(
                tmp / "record.json",
                {
                    "cell": result.spec.run_label,
                    "accuracy": result.accuracy,
                    "history": result.history,
                    "seconds": result.seconds,
                    "bytes_down": result.bytes_down,
                    "bytes_up": result.bytes_up,
                    "fogl": result.fogl,
                    "models_note": result.models_note,
                    "n_test": result.n_test,
                    "start_accuracy": result.start_accuracy,
                    "models": [Path(f).name for f in result.model_files],
                },
            )
