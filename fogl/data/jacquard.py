"""The Jacquard dataset's on-disk layout: reading it, and writing it (for the synthetic auxiliary
set).

Layout (one folder per object, several rendered scenes ``k`` per object)::

    <root>/<object>/<k>_<object>_RGB.png             1024x1024 RGB (any square size is read)
    <root>/<object>/<k>_<object>_perfect_depth.tiff  float32 depth (metres), rendered
    <root>/<object>/<k>_<object>_stereo_depth.tiff   float32 depth from simulated stereo (noisy)
    <root>/<object>/<k>_<object>_mask.png            object mask (0 / 255)
    <root>/<object>/<k>_<object>_grasps.txt          one grasp per line:
    "x;y;theta;opening;jaw_size"

Grasp lines give the centre ``(x, y)`` in pixels, ``theta`` in degrees, the opening and the jaw
size in pixels. ``theta`` is the direction of the opening in image coordinates (y down), which is
this project's grasp angle convention (GG-CNN reads it the same way after its axis flip).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataError
from ..grasp import grasps_to_rectangles
from .images import (
    inpaint_missing_depth,
    read_depth_tiff,
    read_gray,
    read_rgb,
    write_depth_tiff,
    write_gray,
    write_rgb,
)

DEPTH_KINDS = ("perfect", "stereo")
FRAME_PX = 1024  # the dataset's image size; crops are given in this frame (smaller renders scale)


@dataclass(frozen=True)
class JacquardImage:
    """Paths of one Jacquard scene (``prefix`` is ``<root>/<object>/<k>_<object>``)."""

    object_id: str
    scene: str
    prefix: Path

    def path(self, suffix: str) -> Path:
        return self.prefix.with_name(f"{self.prefix.name}_{suffix}")

    @property
    def rgb_path(self) -> Path:
        return self.path("RGB.png")

    def depth_path(self, kind: str = "perfect") -> Path:
        return self.path(f"{kind}_depth.tiff")

    @property
    def mask_path(self) -> Path:
        return self.path("mask.png")

    @property
    def grasps_path(self) -> Path:
        return self.path("grasps.txt")


def index_jacquard(root: str | Path) -> list[JacquardImage]:
    """All scenes of a Jacquard-layout folder, sorted by (object, scene)."""
    root = Path(root)
    if not root.is_dir():
        raise DataError(f"{root}: Jacquard folder not found")
    scenes = []
    for rgb in sorted(root.glob("*/*_RGB.png")):
        stem = rgb.name[: -len("_RGB.png")]
        scene, _, object_id = stem.partition("_")
        if not object_id:
            raise DataError(f"{rgb}: expected a name '<k>_<object>_RGB.png'")
        scenes.append(JacquardImage(object_id, scene, rgb.with_name(stem)))
    if not scenes:
        raise DataError(
            f"{root}: no Jacquard scenes found (expected <root>/<object>/<k>_<object>_RGB.png)"
        )
    return sorted(
        scenes, key=lambda s: (s.object_id, int(s.scene) if s.scene.isdigit() else s.scene)
    )


def read_grasps(path: str | Path) -> np.ndarray:
    """Read a Jacquard grasp file as ``(K, 5)`` grasps ``(cx, cy, theta_radians, opening, jaw)``."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: grasp file not found")
    grasps = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        fields = line.strip().split(";")
        try:
            if len(fields) != 5:
                raise ValueError
            x, y, theta_deg, opening, jaw = (float(v) for v in fields)
        except ValueError:
            raise DataError(
                f"{path}, line {number}: expected 'x;y;theta;opening;jaw_size', got "
                f"{line.strip()!r}"
            ) from None
        grasps.append((x, y, math.radians(theta_deg), opening, jaw))
    if not grasps:
        raise DataError(f"{path}: no grasp lines")
    return np.array(grasps, dtype=np.float64)


def write_grasps(path: str | Path, grasps: np.ndarray) -> None:
    lines = [
        f"{x:.5f};{y:.5f};{math.degrees(t):.4f};{o:.4f};{j:.4f}"
        for x, y, t, o, j in np.asarray(grasps)
    ]
    Path(path).write_text("\n".join(lines) + "\n")


def read_jacquard_image(image: JacquardImage, depth_kind: str = "perfect") -> dict:
    """Load one scene: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres (invalid values
    inpainted), ``mask`` (H, W) bool, ``positives`` (K, 4, 2) rectangles in Cornell corner order."""
    if depth_kind not in DEPTH_KINDS:
        raise DataError(f"Jacquard depth kind must be one of {DEPTH_KINDS}, got {depth_kind!r}")
    rgb = read_rgb(image.rgb_path)
    depth = read_depth_tiff(image.depth_path(depth_kind))
    # Simulated stereo marks failed matches with negative values.
    depth = np.where(depth > 0, depth, 0).astype(np.float32)
    mask = (
        read_gray(image.mask_path) > 0
        if image.mask_path.is_file()
        else np.ones(rgb.shape[:2], dtype=bool)
    )
    grasps = read_grasps(image.grasps_path)
    return {
        "rgb": rgb,
        "depth": inpaint_missing_depth(depth),
        "mask": mask,
        "positives": grasps_to_rectangles(grasps),
    }


def write_jacquard_image(
    root: str | Path, object_id: str, scene: int, rgb, perfect_depth, stereo_depth, mask, grasps
) -> None:
    prefix = Path(root) / object_id / f"{scene}_{object_id}"
    prefix.parent.mkdir(parents=True, exist_ok=True)
    image = JacquardImage(object_id, str(scene), prefix)
    write_rgb(image.rgb_path, rgb)
    write_depth_tiff(image.depth_path("perfect"), perfect_depth)
    write_depth_tiff(image.depth_path("stereo"), stereo_depth)
    write_gray(image.mask_path, (np.asarray(mask) > 0).astype(np.uint8) * 255)
    write_grasps(image.grasps_path, grasps)
