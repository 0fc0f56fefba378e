"""Stage `calibration_generate` (studies/dvc.yaml): the calibration draw, the synthetic
Cornell-layout set and its held-out views rendered as the generate stage renders them but with
calibration.generate_seed (which validate keeps apart from generate.seed). No Jacquard set: the
calibration does not use one.

Reads: calibration.generate_seed, generate.cornell_views_per_object,
generate.heldout_views_per_object, generate.workers
Writes: data/calibration/raw/synthetic-cornell/ (the held-out views in its heldout/)
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import HELDOUT_FOLDER, CornellDraw, Params, calibration_draw
from fogl.data.synthetic import write_synthetic_cornell, write_synthetic_heldout
from fogl.io import atomic_dir

OUT = Path("data/calibration/raw/synthetic-cornell")


def read_params(p: Params) -> CornellDraw:
    return calibration_draw(p)


def main() -> None:
    cfg = read_params(Params.load())
    with atomic_dir(OUT) as tmp:
        plans = write_synthetic_cornell(
            tmp, cfg.seed, cfg.views_per_object, cfg.workers, progress("render cornell", "img")
        )
        heldout = write_synthetic_heldout(
            tmp / HELDOUT_FOLDER,
            cfg.seed,
            cfg.views_per_object,
            cfg.heldout_views_per_object,
            cfg.workers,
            progress("render held-out views", "img"),
        )
    print(
        f"calibration_generate: generator seed {cfg.seed}: {len(plans)} Cornell-layout images "
        f"and {len(heldout)} held-out views in {OUT}"
    )


if __name__ == "__main__":
    run(main)
