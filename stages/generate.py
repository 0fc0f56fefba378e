"""Stage `generate`: render the synthetic Cornell- and Jacquard-layout datasets.

Reads: seed, generate.*   Writes: data/raw/synthetic-cornell/, data/raw/synthetic-jacquard/,
reports/figures/synthetic_contact_sheet.png (one image per Table I category, read back with the
Cornell loader, positive rectangles drawn).
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import GenerateConfig, Params
from fogl.data.categories import TABLE_I, display_name, load_category_map, recategorise
from fogl.data.cornell import index_cornell, read_cornell_image, read_object_names
from fogl.data.synthetic import (
    directory_size_bytes,
    write_synthetic_cornell,
    write_synthetic_jacquard,
)
from fogl.io import atomic_dir, atomic_file
from fogl.reporting.overlays import contact_sheet, draw_rectangles

CORNELL_OUT = Path("data/raw/synthetic-cornell")
JACQUARD_OUT = Path("data/raw/synthetic-jacquard")
SHEET = Path("reports/figures/synthetic_contact_sheet.png")


def write_contact_sheet(cornell_dir: Path, out: Path) -> None:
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
    import cv2

    sheet = contact_sheet(tiles, labels, columns=6, tile_px=330)
    with atomic_file(out, "wb") as f:
        ok, png = cv2.imencode(".png", cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
        f.write(png.tobytes())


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
    with atomic_dir(JACQUARD_OUT) as tmp:
        n_jacquard = write_synthetic_jacquard(
            tmp,
            cfg.seed,
            cfg.jacquard_objects,
            cfg.jacquard_scenes_per_object,
            cfg.workers,
            progress("render jacquard", "img"),
        )
    write_contact_sheet(CORNELL_OUT, SHEET)
    mb = (directory_size_bytes(CORNELL_OUT) + directory_size_bytes(JACQUARD_OUT)) / 1e6
    print(
        f"generate: 885 Cornell-layout images, {n_jacquard} Jacquard-layout scenes, {mb:.1f} MB "
        f"on disk; contact sheet {SHEET}"
    )


if __name__ == "__main__":
    run(main)
