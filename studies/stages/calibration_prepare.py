"""Stage `calibration_prepare` (studies/dvc.yaml): the calibration draw prepared as the prepare
stage prepares the tables' benchmark (Table I recategorisation, crops, working resolution).

Reads: data.category_map, prepare.*
Writes: data/calibration/prepared/cornell/, data/calibration/prepared/cornell-heldout/
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import HELDOUT_FOLDER, Params, PrepareConfig, category_map
from fogl.data.categories import OTHERS
from fogl.data.prepare import prepare_cornell_folder, write_prepared_folder

RAW = Path("data/calibration/raw/synthetic-cornell")
CORNELL_OUT = Path("data/calibration/prepared/cornell")
HELDOUT_OUT = Path("data/calibration/prepared/cornell-heldout")


def read_params(p: Params) -> tuple[Path | None, PrepareConfig]:
    return category_map(p), PrepareConfig.from_params(p)


def main() -> None:
    mapping, cfg = read_params(Params.load())
    for source, out, skip in (
        (RAW, CORNELL_OUT, ()),
        (RAW / HELDOUT_FOLDER, HELDOUT_OUT, OTHERS),  # scored with test images: no "others"
    ):
        prepared = prepare_cornell_folder(
            source,
            cfg.cornell_crop_px,
            cfg.size_px,
            mapping,
            progress(f"prepare {source.name}", "img"),
            skip_categories=skip,
        )
        write_prepared_folder(out, prepared, source, cfg.cornell_crop_px, cfg.size_px)
        print(f"calibration_prepare: {len(prepared['rgb'])} images at {cfg.size_px} px in {out}")


if __name__ == "__main__":
    run(main)
