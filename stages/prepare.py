"""Stage `prepare`: recategorise Cornell (Table I), crop around the grasps, resize, normalise depth,
and write compact tensors; the same for the Jacquard-layout set.

Reads: data.*, prepare.*   Writes: data/prepared/cornell/, data/prepared/jacquard/,
reports/recategorisation.md (Table I with our counts), reports/figures/prepared_contact_sheet.png.
"""

from collections import Counter
from pathlib import Path

import cv2
import numpy as np

from fogl.cli import progress, run
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.categories import TABLE_I, display_name, table_i_markdown
from fogl.data.prepare import prepare_cornell_folder, prepare_jacquard_folder
from fogl.data.prepared import write_prepared
from fogl.io import atomic_dir, atomic_file
from fogl.reporting.overlays import contact_sheet, draw_rectangles

CORNELL_OUT = Path("data/prepared/cornell")
JACQUARD_OUT = Path("data/prepared/jacquard")
TABLE_OUT = Path("reports/recategorisation.md")
SHEET = Path("reports/figures/prepared_contact_sheet.png")
SHEET_ZOOM = 6  # prepared images are tiny; enlarge them for people


def prepared_sheet(prepared: dict, out: Path) -> None:
    first = {}
    for row, entry in enumerate(prepared["index"]):
        first.setdefault(entry["category"], row)
    tiles, labels = [], []
    for _, key, _ in TABLE_I:
        if key not in first:
            continue
        i = first[key]
        rgb = prepared["rgb"][i].transpose(1, 2, 0)
        big = cv2.resize(rgb, None, fx=SHEET_ZOOM, fy=SHEET_ZOOM, interpolation=cv2.INTER_NEAREST)
        tiles.append(
            draw_rectangles(big, (prepared["rectangles"][i] + 0.5) * SHEET_ZOOM - 0.5, thickness=1)
        )
        labels.append(display_name(key))
    sheet = contact_sheet(tiles, labels, columns=8, tile_px=big.shape[1])
    with atomic_file(out, "wb") as f:
        f.write(cv2.imencode(".png", cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))[1].tobytes())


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
    counts = Counter(cornell["counts"])
    with atomic_file(TABLE_OUT) as f:
        f.write(
            "# Recategorised Cornell: Table I of the paper with our counts\n\nSource: "
            f"`{data.cornell_dir}`, {sum(counts.values())} images.\n\n"
        )
        f.write(table_i_markdown(counts) + "\n")
    prepared_sheet(cornell, SHEET)
    rects = np.array([len(r) for r in cornell["rectangles"]])
    print(
        f"prepare: {len(cornell['rgb'])} Cornell images ({rects.mean():.1f} positive rectangles "
        f"each) and {len(jacquard['rgb'])} Jacquard scenes at {cfg.size_px} px"
    )
    if cornell["issues"]:
        print(f"prepare: worked around in {data.cornell_dir}:\n{cornell['issues'].summary()}")


if __name__ == "__main__":
    run(main)
