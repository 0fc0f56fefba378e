"""What a measurement needs beside its numbers: the machine it ran on, and the binomial error
of an accuracy on a test set of a given size."""

from __future__ import annotations

import json
import math
import os
import platform
from pathlib import Path


def machine() -> str:
    """One line: CPU model, cores, Python, torch and its thread count."""
    import torch

    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, torch "
        f"{torch.__version__}, "
        f"{torch.get_num_threads()} torch thread(s)"
    )


def binomial_error(n_test: int) -> float:
    """Binomial standard error (points) of one accuracy near 50% on ``n_test`` images."""
    return 100.0 * math.sqrt(0.25 / n_test)


def difference_error(n_test: int) -> float:
    """Standard error (points) of the difference of two such accuracies: the scale on which a
    changed training trajectory moves a cell."""
    return math.sqrt(2) * binomial_error(n_test)


def test_set_size(root: Path) -> int:
    """Test images under ``root``: the partition stage's test split (every seed holds out the
    same number) and the prepared held-out views."""
    first = sorted((root / "data" / "shards").glob("seed-*/shards.json"))[0]
    heldout = root / "data" / "prepared" / "cornell-heldout" / "meta.json"
    n_heldout = json.loads(heldout.read_text())["images"] if heldout.is_file() else 0
    return len(json.loads(first.read_text())["test"]) + n_heldout
