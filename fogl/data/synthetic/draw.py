"""One draw of the whole benchmark, as a generate stage writes it: the Cornell-layout set with its
held-out views (in its ``heldout/``) and the Jacquard-layout set, each folder written whole or not
at all."""

from __future__ import annotations

from pathlib import Path

from ...config import HELDOUT_FOLDER, GenerateConfig
from ...io import atomic_dir
from .cornell import write_synthetic_cornell, write_synthetic_heldout
from .jacquard import write_synthetic_jacquard


def write_draw(cfg: GenerateConfig, cornell_out: Path, jacquard_out: Path, progress) -> dict:
    """Render the draw of ``cfg.seed`` into the two folders; returns the counts (``cornell``,
    ``heldout``, ``jacquard``). ``progress(desc, unit)`` gives each pass its progress wrapper."""
    with atomic_dir(cornell_out) as tmp:
        plans = write_synthetic_cornell(
            tmp,
            cfg.seed,
            cfg.cornell_views_per_object,
            cfg.workers,
            progress("render cornell", "img"),
        )
        heldout = write_synthetic_heldout(
            tmp / HELDOUT_FOLDER,
            cfg.seed,
            cfg.cornell_views_per_object,
            cfg.heldout_views_per_object,
            cfg.workers,
            progress("render held-out views", "img"),
        )
    with atomic_dir(jacquard_out) as tmp:
        n_jacquard = write_synthetic_jacquard(
            tmp,
            cfg.seed,
            cfg.jacquard_objects,
            cfg.jacquard_scenes_per_object,
            cfg.workers,
            progress("render jacquard", "img"),
            cfg.jacquard_size_px,
        )
    return {"cornell": len(plans), "heldout": len(heldout), "jacquard": n_jacquard}
