"""Stage `prepare`: recategorise Cornell (Table I), crop around the grasps, resize, normalise depth,
and write compact tensors; the same for the Jacquard-layout set.

Reads: data.*, prepare.*   Writes: data/prepared/cornell/, data/prepared/jacquard/ (the Table I
count and the contact sheet drawn from them are the data_report stage's).
"""

from pathlib import Path

import numpy as np

from fogl.cli import progress, run
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.prepare import prepare_cornell_folder, prepare_jacquard_folder
from fogl.data.prepared import write_prepared
from fogl.io import atomic_dir

CORNELL_OUT = Path("data/prepared/cornell")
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
    jacquard = prepare_jacquard_folder(
        data.jacquard_dir,
        cfg.jacquard_crop_px,
        cfg.size_px,
        data.jacquard_depth,
        progress("prepare jacquard", "img"),
    )
    for out, prepared, source, crop in (
        (CORNELL_OUT, cornell, data.cornell_dir, cfg.cornell_crop_px),
        (JACQUARD_OUT, jacquard, data.jacquard_dir, cfg.jacquard_crop_px),
    ):
        meta = {
            "source": str(source),
            "crop_px": crop,
            "size_px": cfg.size_px,
            "images": len(prepared["rgb"]),
            "counts": prepared["counts"],
        }
        if "issues" in prepared:  # what the loader worked around, per file
            meta["issues"] = prepared["issues"].counts()
        with atomic_dir(out) as tmp:
            write_prepared(
                tmp,
                prepared["rgb"],
                prepared["depth"],
                prepared["rectangles"],
                prepared["index"],
                meta,
            )
    rects = np.array([len(r) for r in cornell["rectangles"]])
    print(
        f"prepare: {len(cornell['rgb'])} Cornell images ({rects.mean():.1f} positive rectangles "
        f"each) and {len(jacquard['rgb'])} Jacquard scenes at {cfg.size_px} px"
    )
    if cornell["issues"]:
        print(f"prepare: worked around in {data.cornell_dir}:\n{cornell['issues'].summary()}")


if __name__ == "__main__":
    run(main)
