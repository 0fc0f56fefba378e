"""Stage `prepare`: recategorise Cornell (Table I), crop around the grasps, resize, normalise depth,
and write compact tensors; the same for the held-out Cornell views and the Jacquard-layout set.

Reads: data.*, prepare.*   Writes: data/prepared/cornell/, data/prepared/cornell-heldout/ (from
<data.cornell_dir>/heldout; only a meta.json with "images": 0 where there is none),
data/prepared/jacquard/ (the Table I count and the contact sheet drawn from them are the
data_report stage's).
"""

from pathlib import Path

import numpy as np

from fogl.cli import progress, run
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.categories import OTHERS
from fogl.data.prepare import (
    prepare_cornell_folder,
    prepare_jacquard_folder,
    write_prepared_folder,
)
from fogl.io import atomic_dir, write_json

CORNELL_OUT = Path("data/prepared/cornell")
HELDOUT_OUT = Path("data/prepared/cornell-heldout")
JACQUARD_OUT = Path("data/prepared/jacquard")


def read_params(p: Params) -> tuple[DataConfig, PrepareConfig]:
    return DataConfig.from_params(p), PrepareConfig.from_params(p)


def main() -> None:
    data, cfg = read_params(Params.load())
    cornell = prepare_cornell_folder(
        data.cornell_dir,
        cfg.cornell_crop_px,
        cfg.size_px,
        data.category_map,
        progress("prepare cornell", "img"),
    )
    heldout = None
    if data.heldout_dir is not None:
        heldout = prepare_cornell_folder(
            data.heldout_dir,
            cfg.cornell_crop_px,
            cfg.size_px,
            data.category_map,
            progress("prepare held-out", "img"),
            skip_categories=OTHERS,  # scored with the test split, which has no "others"
        )
    jacquard = prepare_jacquard_folder(
        data.jacquard_dir,
        cfg.jacquard_crop_px,
        cfg.size_px,
        data.jacquard_depth,
        progress("prepare jacquard", "img"),
    )
    if heldout is None:
        with atomic_dir(HELDOUT_OUT) as tmp:
            write_json(tmp / "meta.json", {"source": "", "images": 0})
    for out, prepared, source, crop in (
        (CORNELL_OUT, cornell, data.cornell_dir, cfg.cornell_crop_px),
        (HELDOUT_OUT, heldout, data.heldout_dir, cfg.cornell_crop_px),
        (JACQUARD_OUT, jacquard, data.jacquard_dir, cfg.jacquard_crop_px),
    ):
        if prepared is not None:
            write_prepared_folder(out, prepared, source, crop, cfg.size_px)
    rects = np.array([len(r) for r in cornell["rectangles"]])
    n_heldout = 0 if heldout is None else len(heldout["rgb"])
    print(
        f"prepare: {len(cornell['rgb'])} Cornell images ({rects.mean():.1f} positive rectangles "
        f"each), {n_heldout} held-out views and {len(jacquard['rgb'])} Jacquard scenes at "
        f"{cfg.size_px} px"
    )
    for source, prepared in ((data.cornell_dir, cornell), (data.heldout_dir, heldout)):
        if prepared is not None and prepared["issues"]:
            print(f"prepare: worked around in {source}:\n{prepared['issues'].summary()}")


if __name__ == "__main__":
    run(main)
