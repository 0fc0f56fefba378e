"""Experiments: what a table cell is (:class:`CellSpec`), how one is built and run
(:func:`build_run`), the paper's five experiments as table layouts, the process pool that runs
many cells, and the focus experiment's stages."""

from .run import Datasets, Run, build_run, run_cell
from .spec import CellResult, CellSpec

__all__ = ["CellResult", "CellSpec", "Datasets", "Run", "build_run", "run_cell"]
