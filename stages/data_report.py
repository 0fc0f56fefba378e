"""Stages `synthetic_report` and `data_report`: the pictures and the Table I count of the data,
drawn from the generate and prepare stages' cached outputs, so a failed or stopped data stage
loses none of them (they are redrawn from what DVC restores), and a real Cornell folder needs no
synthetic data for its report.

    python stages/data_report.py synthetic   # reports/figures/synthetic_contact_sheet.png: one
                                             # image per Table I category, read back with the
                                             # Cornell loader, positive rectangles drawn
    python stages/data_report.py prepared    # reports/figures/prepared_contact_sheet.png (the
                                             # same at the working resolution) and
                                             # reports/recategorisation.md (Table I, our counts)

Reads: no params
"""

import sys
from collections import Counter
from pathlib import Path

import cv2
import numpy as np

from fogl.cli import run
from fogl.config import Params
from fogl.data.categories import (
    TABLE_I,
    display_name,
    load_category_map,
    recategorise,
    table_i_markdown,
)
from fogl.data.cornell import index_cornell, read_cornell_image, read_object_names
from fogl.data.prepared import PreparedDataset, PreparedRoot, load_prepared
from fogl.errors import ConfigError
from fogl.io import atomic_file
from fogl.reporting.overlays import contact_sheet, draw_rectangles

SYNTHETIC = Path("data/raw/synthetic-cornell")
PREPARED = PreparedRoot.of_budget("study").cornell  # the working images the question is asked on
SYNTHETIC_SHEET = Path("reports/figures/synthetic_contact_sheet.png")
PREPARED_SHEET = Path("reports/figures/prepared_contact_sheet.png")
TABLE_OUT = Path("reports/recategorisation.md")
SHEET_ZOOM = 6  # prepared images are tiny; enlarge them for people


def write_png(out: Path, rgb: np.ndarray) -> None:
    with atomic_file(out, "wb") as f:
        f.write(cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))[1].tobytes())


def synthetic_sheet(cornell_dir: Path) -> np.ndarray:
    images = {im.image_id: im for im in index_cornell(cornell_dir)}
    categories = recategorise(read_object_names(cornell_dir), load_category_map())
    first = {}
    for image_id in sorted(categories):
        first.setdefault(categories[image_id].category, image_id)
    tiles, labels = [], []
    for large, key, _ in TABLE_I:
        sample = read_cornell_image(images[first[key]])
        tiles.append(draw_rectangles(sample["rgb"], sample["positives"])[60:420, 100:540])
        labels.append(f"{large}/{display_name(key)}  pcd{first[key]:04d}")
    return contact_sheet(tiles, labels, columns=6, tile_px=330)


def prepared_sheet(prepared: PreparedDataset) -> np.ndarray:
    first = {}
    for row, category in enumerate(prepared.categories):
        first.setdefault(category, row)
    tiles, labels = [], []
    for _, key, _ in TABLE_I:
        if key not in first:
            continue
        i = first[key]
        rgb = prepared.rgb[i].transpose(1, 2, 0)
        big = cv2.resize(rgb, None, fx=SHEET_ZOOM, fy=SHEET_ZOOM, interpolation=cv2.INTER_NEAREST)
        rects = (prepared.positives(i) + 0.5) * SHEET_ZOOM - 0.5
        tiles.append(draw_rectangles(big, rects, thickness=1))
        labels.append(display_name(key))
    return contact_sheet(tiles, labels, columns=8, tile_px=big.shape[1])


def read_params(p: Params) -> None:
    """Everything comes from the data stages' outputs."""


def main() -> None:
    read_params(Params.load())
    which = sys.argv[1] if len(sys.argv) > 1 else ""
    if which == "synthetic":
        write_png(SYNTHETIC_SHEET, synthetic_sheet(SYNTHETIC))
        print(f"synthetic_report: {SYNTHETIC_SHEET}")
        return
    if which != "prepared":
        raise ConfigError(f"data_report: expected 'synthetic' or 'prepared', got {which!r}")
    prepared = load_prepared(PREPARED)
    write_png(PREPARED_SHEET, prepared_sheet(prepared))
    counts = Counter(prepared.meta["counts"])
    with atomic_file(TABLE_OUT) as f:
        f.write(
            "# Recategorised Cornell: Table I of the paper with our counts\n\nSource: "
            f"`{prepared.meta['source']}`, {sum(counts.values())} images.\n\n"
        )
        f.write(table_i_markdown(counts) + "\n")
    print(f"data_report: {PREPARED_SHEET}, {TABLE_OUT}")


if __name__ == "__main__":
    run(main)
