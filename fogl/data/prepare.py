"""The prepare step: read a Cornell- or Jacquard-layout folder with the real loaders, recategorise,
crop and resize, and return arrays for :func:`fogl.data.prepared.write_prepared`
(:func:`write_prepared_folder` writes them with their meta.json)."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from ..errors import DataError
from ..io import atomic_dir, write_json
from .categories import OTHERS, load_category_map, recategorise
from .cornell import UNKNOWN_IMAGE, index_cornell, read_cornell_image, read_object_names
from .issues import DataIssues
from .jacquard import FRAME_PX, index_jacquard, read_jacquard_image
from .prepared import prepare_image, write_prepared


def prepare_cornell_folder(
    root: str | Path,
    crop_px: int,
    size_px: int,
    category_map: str | Path | None = None,
    progress=None,
    skip_categories: tuple[str, ...] = (),
) -> dict:
    """Prepare every image of a Cornell-layout folder, but those of ``skip_categories``.

    Returns:
        dict with ``rgb``, ``depth``, ``rectangles`` (lists, one entry per image), ``index`` (rows
        for index.csv), ``counts`` (images per category) and ``issues`` (:class:`DataIssues`:
        the rectangles dropped for a NaN and the z.txt lines for images that do not exist).
    """
    root = Path(root)
    images = index_cornell(root)
    issues = DataIssues()
    where: dict[int, list] = {}
    names = read_object_names(root, where)
    present = {im.image_id for im in images}
    for image_id in sorted(set(names) - present):
        for path, line in where[image_id]:
            issues.add(path, UNKNOWN_IMAGE, line)
    missing = [im.image_id for im in images if im.image_id not in names]
    if missing:
        raise DataError(
            f"{root}: z.txt has no object name for image(s) "
            f"{', '.join(f'{i:04d}' for i in missing[:5])}"
        )
    categories = recategorise(
        {im.image_id: names[im.image_id] for im in images},
        load_category_map(category_map),
        source=f"{root}/z.txt",
    )
    out = {"rgb": [], "depth": [], "rectangles": [], "index": []}
    images = [im for im in images if categories[im.image_id].category not in skip_categories]
    for im in progress(images) if progress else images:
        sample = read_cornell_image(im, issues)
        rgb, depth, rects = prepare_image(
            sample["rgb"], sample["depth"], sample["positives"], crop_px, size_px
        )
        out["rgb"].append(rgb)
        out["depth"].append(depth)
        out["rectangles"].append(rects)
        c = categories[im.image_id]
        out["index"].append(
            {
                "image_id": im.image_id,
                "object_name": names[im.image_id],
                "category": c.category,
                "large_category": c.large,
            }
        )
    out["counts"] = dict(sorted(Counter(row["category"] for row in out["index"]).items()))
    out["issues"] = issues
    return out


def prepare_jacquard_folder(
    root: str | Path, crop_px: int, size_px: int, depth_kind: str, progress=None
) -> dict:
    """Prepare every scene of a Jacquard-layout folder (category ``jacquard``). ``crop_px`` is
    the crop in Jacquard's 1024 px frame: a scene of another size is cropped at the same fraction
    of its width."""
    scenes = index_jacquard(root)
    out = {"rgb": [], "depth": [], "rectangles": [], "index": []}
    for scene in progress(scenes) if progress else scenes:
        sample = read_jacquard_image(scene, depth_kind)
        crop = max(1, round(crop_px * sample["rgb"].shape[1] / FRAME_PX))
        rgb, depth, rects = prepare_image(
            sample["rgb"], sample["depth"], sample["positives"], crop, size_px
        )
        out["rgb"].append(rgb)
        out["depth"].append(depth)
        out["rectangles"].append(rects)
        out["index"].append(
            {
                "image_id": f"{scene.scene}_{scene.object_id}",
                "object_name": scene.object_id,
                "category": "jacquard",
                "large_category": "jacquard",
            }
        )
    out["counts"] = {"jacquard": len(scenes)}
    return out


def write_prepared_folder(
    out_dir: str | Path, prepared: dict, source: str | Path, crop_px: int, size_px: int
) -> None:
    """Write one prepared dataset (the dict :func:`prepare_cornell_folder` or
    :func:`prepare_jacquard_folder` returns) into ``out_dir``, replacing it only once written,
    with its meta.json: the source folder, crop and working size, image count, images per
    category and what the loader worked around, per file."""
    meta = {
        "source": str(source),
        "crop_px": crop_px,
        "size_px": size_px,
        "images": len(prepared["rgb"]),
        "counts": prepared["counts"],
    }
    if "issues" in prepared:
        meta["issues"] = prepared["issues"].counts()
    with atomic_dir(out_dir) as tmp:
        write_prepared(
            tmp,
            prepared["rgb"],
            prepared["depth"],
            prepared["rectangles"],
            prepared["index"],
            meta,
        )


def prepare_datasets(
    data, cfg, cornell_out: Path, heldout_out: Path, jacquard_out: Path, progress=None
) -> tuple[dict, dict | None, dict]:
    """The prepare stage's work for a :class:`~fogl.config.DataConfig` and
    :class:`~fogl.config.PrepareConfig`: the Cornell folder, its held-out views (a meta.json with
    ``"images": 0`` where the folder has none; the ``others`` categories left out, as the
    held-out views are scored with the test split, which has none) and the Jacquard folder,
    each written to its folder. Returns the three prepared dicts (``None`` for absent held-out
    views). ``progress(desc, unit)`` gives each pass its progress wrapper."""

    def bar(desc):
        return progress(desc, "img") if progress else None

    cornell = prepare_cornell_folder(
        data.cornell_dir,
        cfg.cornell_crop_px,
        cfg.size_px,
        data.category_map,
        bar("prepare cornell"),
    )
    heldout = None
    if data.heldout_dir is not None:
        heldout = prepare_cornell_folder(
            data.heldout_dir,
            cfg.cornell_crop_px,
            cfg.size_px,
            data.category_map,
            bar("prepare held-out"),
            skip_categories=OTHERS,
        )
    jacquard = prepare_jacquard_folder(
        data.jacquard_dir,
        cfg.jacquard_crop_px,
        cfg.size_px,
        data.jacquard_depth,
        bar("prepare jacquard"),
    )
    if heldout is None:
        with atomic_dir(heldout_out) as tmp:
            write_json(tmp / "meta.json", {"source": "", "images": 0})
    for out, prepared, source, crop in (
        (cornell_out, cornell, data.cornell_dir, cfg.cornell_crop_px),
        (heldout_out, heldout, data.heldout_dir, cfg.cornell_crop_px),
        (jacquard_out, jacquard, data.jacquard_dir, cfg.jacquard_crop_px),
    ):
        if prepared is not None:
            write_prepared_folder(out, prepared, source, crop, cfg.size_px)
    return cornell, heldout, jacquard


PREPARED_FOLDERS = ("cornell", "cornell-heldout", "jacquard")  # what a prepared root holds


def prepared_at_size(prepared: Path, data, cfg, into: Path) -> Path:
    """A root of :data:`PREPARED_FOLDERS` at ``cfg.size_px``: ``prepared`` where it was prepared
    at that size, else ``into``, where ``data`` is prepared at it (once: a root already there at
    that size is kept). For tools that measure at another resolution than the pipeline's."""
    for root in (Path(prepared), Path(into)):
        meta = root / "cornell" / "meta.json"
        if meta.is_file() and json.loads(meta.read_text())["size_px"] == cfg.size_px:
            return root
    prepare_datasets(data, cfg, *(Path(into) / name for name in PREPARED_FOLDERS))
    return Path(into)
