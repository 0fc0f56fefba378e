"""Stage `generate`: render the synthetic Cornell- and Jacquard-layout datasets, and the held-out
views of the Cornell set's objects.

Reads: generate.*   Writes: data/raw/synthetic-cornell/ (the held-out views in its heldout/),
data/raw/synthetic-jacquard/ (their contact sheet is the data_report stage's).
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import HELDOUT_FOLDER, GenerateConfig, Params
from fogl.data.synthetic import (
    directory_size_bytes,
    write_synthetic_cornell,
    write_synthetic_heldout,
    write_synthetic_jacquard,
)
from fogl.io import atomic_dir

CORNELL_OUT = Path("data/raw/synthetic-cornell")
JACQUARD_OUT = Path("data/raw/synthetic-jacquard")


def read_params(p: Params) -> GenerateConfig:
    return GenerateConfig.from_params(p)


def main() -> None:
    cfg = read_params(Params.load())
    with atomic_dir(CORNELL_OUT) as tmp:
        write_synthetic_cornell(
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
    mb = (directory_size_bytes(CORNELL_OUT) + directory_size_bytes(JACQUARD_OUT)) / 1e6
    print(
        f"generate: 885 Cornell-layout images, {len(heldout)} held-out views of their objects, "
        f"{n_jacquard} Jacquard-layout scenes at {cfg.jacquard_size_px} px, {mb:.1f} MB on disk"
    )


if __name__ == "__main__":
    run(main)
