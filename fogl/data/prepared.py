"""Prepared datasets: cropped, resized, normalised tensors that training reads without decoding
images.

A prepared dataset is a folder (a DVC output) with

``rgb.npy``         ``(N, 3, S, S)`` uint8, RGB
``depth.npy``       ``(N, 1, S, S)`` float32, depth minus its mean over the crop, clipped to [-1, 1]
                    (GG-CNN's normalisation; metres before clipping)
``rectangles.npy``  ``(N, G, 4, 2)`` float32 positive rectangles in working-resolution pixels,
                    Cornell corner order, padded with NaN to the largest count G
``index.csv``       one row per image: ``row, image_id, object_name, category, large_category``
``meta.json``       source folder, crop and working size, counts

The crop is a ``crop_px`` square centred on the mean centre of the image's positive rectangles
(clamped to the image), as GG-CNN and GR-ConvNet crop Cornell; it is resized to ``size_px`` with
area interpolation. All files are written with ``numpy.save`` / sorted JSON, so the same inputs
give byte-identical outputs.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..errors import ConfigError, DataError
from ..grasp import crop_resize_matrix, transform_rectangles
from ..io import read_json, write_json

INDEX_COLUMNS = ("row", "image_id", "object_name", "category", "large_category")
PREPARED = Path("data/prepared")  # the prepare stage's output: one root per budget
CALIBRATION_PREPARED = Path("data/calibration/prepared")  # the calibration draw's, the same way


@dataclass(frozen=True)
class PreparedRoot:
    """A folder of the prepared sets at one working size: ``cornell/`` (the robots, test split
    and server ``others``), ``cornell-heldout/`` (held-out views scored with the test split) and
    ``jacquard/`` (the Jacquard-layout server set)."""

    path: Path

    @classmethod
    def of_budget(cls, budget: str, base: Path = PREPARED) -> PreparedRoot:
        """The root at a budget's size: ``data/prepared/<study|sweep>/`` (the prepare stage's),
        or under ``base`` (:data:`CALIBRATION_PREPARED`: the calibration draw's)."""
        return cls(Path(base) / budget)

    @property
    def cornell(self) -> Path:
        return self.path / "cornell"

    @property
    def heldout(self) -> Path:
        return self.path / "cornell-heldout"

    @property
    def jacquard(self) -> Path:
        return self.path / "jacquard"

    @property
    def folders(self) -> tuple[Path, Path, Path]:
        """(cornell, jacquard, held-out): what a run loads, in Datasets.load's order."""
        return self.cornell, self.jacquard, self.heldout


def crop_window(
    positives: np.ndarray, image_shape: tuple[int, int], crop_px: int
) -> tuple[int, int]:
    """Top-left ``(x0, y0)`` of the crop centred on the positives' mean centre, kept inside the
    image."""
    h, w = image_shape
    if crop_px > min(h, w):
        raise ConfigError(f"prepare.crop_px = {crop_px} is larger than the {w}x{h} image")
    centre = positives.reshape(-1, 2).mean(axis=0)
    x0 = int(round(centre[0] - crop_px / 2))
    y0 = int(round(centre[1] - crop_px / 2))
    return min(max(x0, 0), w - crop_px), min(max(y0, 0), h - crop_px)


def prepare_image(
    rgb: np.ndarray, depth: np.ndarray, positives: np.ndarray, crop_px: int, size_px: int
):
    """Crop, resize and normalise one image.

    Args:
        rgb: ``(H, W, 3)`` uint8 RGB. depth: ``(H, W)`` float32 metres (no missing values).
        positives: ``(K, 4, 2)`` rectangles in image pixels.

    Returns:
        ``rgb (3, S, S) uint8``, ``depth (1, S, S) float32`` normalised, ``rectangles (K, 4, 2)``
        in working-resolution pixels.
    """
    x0, y0 = crop_window(positives, depth.shape, crop_px)
    window = (slice(y0, y0 + crop_px), slice(x0, x0 + crop_px))
    small_rgb = cv2.resize(rgb[window], (size_px, size_px), interpolation=cv2.INTER_AREA)
    small_depth = cv2.resize(depth[window], (size_px, size_px), interpolation=cv2.INTER_AREA)
    small_depth = np.clip(small_depth - small_depth.mean(), -1.0, 1.0).astype(np.float32)
    rects = transform_rectangles(positives, crop_resize_matrix(x0, y0, crop_px, size_px))
    return (
        np.ascontiguousarray(small_rgb.transpose(2, 0, 1)),
        small_depth[None],
        rects.astype(np.float32),
    )


def pad_rectangles(rect_lists: list[np.ndarray]) -> np.ndarray:
    """Stack per-image ``(K_i, 4, 2)`` rectangles into ``(N, max K, 4, 2)`` padded with NaN."""
    g = max(len(r) for r in rect_lists)
    out = np.full((len(rect_lists), g, 4, 2), np.nan, dtype=np.float32)
    for i, r in enumerate(rect_lists):
        out[i, : len(r)] = r
    return out


@dataclass
class PreparedDataset:
    """A prepared dataset in memory (see the module docstring for shapes and units)."""

    rgb: np.ndarray
    depth: np.ndarray
    rectangles: np.ndarray
    index: list[dict]
    meta: dict

    def __len__(self) -> int:
        return len(self.rgb)

    @property
    def categories(self) -> list[str]:
        return [row["category"] for row in self.index]

    def positives(self, i: int) -> np.ndarray:
        r = self.rectangles[i]
        return r[np.isfinite(r).all(axis=(1, 2))]


def write_prepared(
    out_dir: str | Path, rgb: list, depth: list, rectangles: list, index: list[dict], meta: dict
) -> None:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    np.save(out_dir / "rgb.npy", np.stack(rgb))
    np.save(out_dir / "depth.npy", np.stack(depth))
    np.save(out_dir / "rectangles.npy", pad_rectangles(rectangles))
    with (out_dir / "index.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=INDEX_COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row, entry in enumerate(index):
            writer.writerow({"row": row, **{k: entry[k] for k in INDEX_COLUMNS[1:]}})
    write_json(out_dir / "meta.json", meta)


def load_prepared(path: str | Path) -> PreparedDataset:
    path = Path(path)
    if not path.is_dir():
        raise DataError(f"{path}: prepared dataset folder not found (run the prepare stage)")
    arrays = {}
    for name in ("rgb", "depth", "rectangles"):
        f = path / f"{name}.npy"
        if not f.is_file():
            raise DataError(f"{f}: missing from the prepared dataset")
        try:
            arrays[name] = np.load(f)
        except ValueError as e:
            raise DataError(f"{f}: not a readable .npy array ({e})") from e
    with (path / "index.csv").open(newline="") as f:
        index = list(csv.DictReader(f))
    n = len(arrays["rgb"])
    if not (len(arrays["depth"]) == len(arrays["rectangles"]) == len(index) == n):
        raise DataError(f"{path}: rgb, depth, rectangles and index.csv disagree on the image count")
    return PreparedDataset(
        arrays["rgb"], arrays["depth"], arrays["rectangles"], index, read_json(path / "meta.json")
    )
