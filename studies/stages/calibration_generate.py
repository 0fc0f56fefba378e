"""Stage `calibration_generate` (studies/dvc.yaml): the calibration draw, the synthetic
Cornell-layout set with its held-out views and the Jacquard-layout set, rendered as the generate
stage renders them but with calibration.generate_seed (which validate keeps apart from
generate.seed). Its Jacquard set lets a budget's cost be timed on every kind of table cell
without running one on the tables' draw.

Reads: calibration.generate_seed, generate.* (the seed apart)
Writes: data/calibration/raw/synthetic-cornell/ (the held-out views in its heldout/),
data/calibration/raw/synthetic-jacquard/
"""

from fogl.cli import progress, run
from fogl.config import (
    CALIBRATION_RAW,
    HELDOUT_FOLDER,
    GenerateConfig,
    Params,
    calibration_seed,
)
from fogl.data.synthetic import (
    write_synthetic_cornell,
    write_synthetic_heldout,
    write_synthetic_jacquard,
)
from fogl.io import atomic_dir

CORNELL_OUT = CALIBRATION_RAW / "synthetic-cornell"
JACQUARD_OUT = CALIBRATION_RAW / "synthetic-jacquard"


def read_params(p: Params) -> GenerateConfig:
    return GenerateConfig.from_params(p, calibration_seed(p))


def main() -> None:
    cfg = read_params(Params.load())
    with atomic_dir(CORNELL_OUT) as tmp:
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
    with atomic_dir(JACQUARD_OUT) as tmp:
        n_jacquard = write_synthetic_jacquard(
            tmp,
            cfg.seed,
            cfg.jacquard_objects,
            cfg.jacquard_scenes_per_object,
            cfg.workers,
            progress("render jacquard", "img"),
            cfg.jacquard_size_px,
        )
    print(
        f"calibration_generate: generator seed {cfg.seed}: {len(plans)} Cornell-layout images, "
        f"{len(heldout)} held-out views and {n_jacquard} Jacquard-layout scenes"
    )


if __name__ == "__main__":
    run(main)
