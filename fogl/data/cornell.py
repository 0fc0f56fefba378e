"""The Cornell grasping dataset's on-disk layout: reading it, and writing it (for the synthetic
benchmark).

Layout (extended Cornell, 885 images with ids 0100-0949 and 1000-1034)::

    <root>/z.txt                   object map: "image_id object_id object_name background_id" per
    line
    <root>/NN/pcdXXXXr.png          640x480 RGB, NN = XXXX // 100 as two digits
    <root>/NN/pcdXXXXd.tiff         float32 depth in metres (optional if the point cloud is there)
    <root>/NN/pcdXXXX.txt           point cloud (PCD ascii: "x y z rgb index"), read when the tiff
    is absent
    <root>/NN/pcdXXXXcpos.txt       positive rectangles: 4 lines "x y" per rectangle (pixels)
    <root>/NN/pcdXXXXcneg.txt       negative rectangles, same format

Rectangles containing NaN are skipped (the dataset has some) and counted in a :class:`DataIssues`,
as are ``z.txt`` lines for images that do not exist. ``z.txt`` may also sit inside the
image folders; every ``z.txt`` found there is read. Several lines per image are allowed; the first
line of an image gives its object name. Other folders (such as ``heldout/``, more views of the
same objects in a layout of their own) are not part of the set.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataError
from .images import inpaint_missing_depth, read_depth_tiff, read_rgb, write_depth_tiff, write_rgb
from .issues import DataIssues

_IMAGE_RE = re.compile(r"^pcd(\d{4})r\.png$")
# Cornell point clouds store millimetres; depth images are in metres.
_PCD_UNITS_PER_METRE = 1000.0


@dataclass(frozen=True)
class CornellImage:
    """Paths of one Cornell image's files (``prefix`` is ``<root>/NN/pcdXXXX``)."""

    image_id: int
    prefix: Path

    @property
    def rgb_path(self) -> Path:
        return self.prefix.with_name(self.prefix.name + "r.png")

    @property
    def depth_path(self) -> Path:
        return self.prefix.with_name(self.prefix.name + "d.tiff")

    @property
    def pcd_path(self) -> Path:
        return self.prefix.with_name(self.prefix.name + ".txt")

    @property
    def positive_path(self) -> Path:
        return self.prefix.with_name(self.prefix.name + "cpos.txt")

    @property
    def negative_path(self) -> Path:
        return self.prefix.with_name(self.prefix.name + "cneg.txt")


def image_prefix(root: str | Path, image_id: int) -> Path:
    return Path(root) / f"{image_id // 100:02d}" / f"pcd{image_id:04d}"


def index_cornell(root: str | Path) -> list[CornellImage]:
    """All images of a Cornell-layout folder, sorted by image id."""
    root = Path(root)
    if not root.is_dir():
        raise DataError(f"{root}: Cornell folder not found")
    images = []
    for folder in sorted(
        p for p in root.iterdir() if p.is_dir() and re.fullmatch(r"\d{2}", p.name)
    ):
        for f in sorted(folder.iterdir()):
            m = _IMAGE_RE.match(f.name)
            if m:
                images.append(CornellImage(int(m.group(1)), folder / f"pcd{m.group(1)}"))
    if not images:
        raise DataError(f"{root}: no Cornell images found (expected <root>/NN/pcdXXXXr.png)")
    return sorted(images, key=lambda im: im.image_id)


NAN_RECTANGLE = "rectangle(s) with a NaN coordinate dropped"
UNKNOWN_IMAGE = "z.txt line(s) for an image that does not exist ignored"


def read_rectangles(path: str | Path, issues: DataIssues | None = None) -> np.ndarray:
    """Read a Cornell rectangle file.

    Returns:
        ``(K, 4, 2)`` float64 corners ``(x, y)`` in pixels, file order; rectangles with a NaN
        coordinate are dropped (each one noted in ``issues``, by its first line). Blank lines
        are ignored.

    Raises:
        DataError: missing file, a line that is not two numbers, or a count of coordinate lines
            that is not a multiple of 4 (the message names the file and line).
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: rectangle file not found")
    points, line_numbers = [], []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 2:
            raise DataError(
                f"{path}, line {number}: expected two numbers 'x y', got {line.strip()!r}"
            )
        try:
            points.append((float(fields[0]), float(fields[1])))
        except ValueError:
            raise DataError(
                f"{path}, line {number}: expected two numbers 'x y', got {line.strip()!r}"
            ) from None
        line_numbers.append(number)
    if len(points) % 4:
        start = line_numbers[len(points) - len(points) % 4]
        raise DataError(
            f"{path}: {len(points)} coordinate lines is not a multiple of 4; "
            f"the rectangle starting at line {start} is incomplete"
        )
    rects = np.array(points, dtype=np.float64).reshape(-1, 4, 2)
    finite = np.isfinite(rects).all(axis=(1, 2))
    if issues is not None:
        for k in np.flatnonzero(~finite):
            issues.add(path, NAN_RECTANGLE, line_numbers[4 * k])
    return rects[finite]


def write_rectangles(path: str | Path, rectangles: np.ndarray) -> None:
    """Write ``(K, 4, 2)`` rectangles in Cornell format (4 lines ``x y`` each)."""
    lines = [f"{x:.3f} {y:.3f}" for rect in np.asarray(rectangles) for x, y in rect]
    Path(path).write_text("\n".join(lines) + ("\n" if lines else ""))


def depth_from_point_cloud(path: str | Path, shape: tuple[int, int]) -> np.ndarray:
    """Depth image (metres) from a Cornell ``pcdXXXX.txt`` point cloud, as GG-CNN builds it.

    Each data line is ``x y z rgb index`` with ``index = row * width + column``; the depth of a
    pixel is the point's distance from the camera. Pixels without a point are 0 (inpaint later).
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: point cloud file not found")
    height, width = shape
    depth = np.zeros(shape, dtype=np.float32)
    lines = path.read_text().splitlines()
    # Points follow the PCD header's "DATA ascii" line; a file without a header is all points.
    header_end = next((i + 1 for i, line in enumerate(lines) if line.startswith("DATA")), 0)
    rows = []
    for number, line in enumerate(lines[header_end:], start=header_end + 1):
        fields = line.split()
        if not fields:
            continue
        try:
            if len(fields) != 5:
                raise ValueError
            rows.append([float(v) for v in fields])
        except ValueError:
            raise DataError(
                f"{path}, line {number}: expected 'x y z rgb index', got {line.strip()!r}"
            ) from None
    if not rows:
        raise DataError(f"{path}: no point lines 'x y z rgb index' found")
    pts = np.array(rows)
    index = pts[:, 4].astype(np.int64)
    if index.min() < 0 or index.max() >= height * width:
        raise DataError(f"{path}: point index outside a {width}x{height} image")
    depth.flat[index] = np.linalg.norm(pts[:, :3], axis=1) / _PCD_UNITS_PER_METRE
    return depth


def read_object_names(root: str | Path, where: dict | None = None) -> dict[int, str]:
    """Object name per image id from every ``z.txt`` in ``root`` or its image folders; ``where``,
    if given, receives each image id's ``[(file, line), ...]``."""
    root = Path(root)
    folders = sorted(p for p in root.glob("*/z.txt") if re.fullmatch(r"\d{2}", p.parent.name))
    files = [p for p in [root / "z.txt", *folders] if p.is_file()]
    if not files:
        raise DataError(f"{root}: no z.txt found (needed for the object name of each image)")
    names: dict[int, str] = {}
    for path in files:
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            fields = line.replace(",", " ").split()
            if not fields:
                continue
            if len(fields) < 3:
                raise DataError(
                    f"{path}, line {number}: expected 'image_id object_id object_name "
                    f"background_id', got {line.strip()!r}"
                )
            try:
                image_id = int(fields[0])
            except ValueError:
                raise DataError(
                    f"{path}, line {number}: image id {fields[0]!r} is not an integer"
                ) from None
            names.setdefault(image_id, fields[2])
            if where is not None:
                where.setdefault(image_id, []).append((path, number))
    return names


def read_cornell_image(image: CornellImage, issues: DataIssues | None = None) -> dict:
    """Load one image: ``rgb`` (H, W, 3) uint8 RGB, ``depth`` (H, W) float32 metres (missing
    values inpainted), ``positives`` and ``negatives`` (K, 4, 2) rectangles in pixels (dropped
    rectangles noted in ``issues``)."""
    rgb = read_rgb(image.rgb_path)
    if image.depth_path.is_file():
        depth = read_depth_tiff(image.depth_path)
    elif image.pcd_path.is_file():
        depth = depth_from_point_cloud(image.pcd_path, rgb.shape[:2])
    else:
        raise DataError(
            f"{image.depth_path}: depth not found, and no point cloud {image.pcd_path.name} to "
            "build it from"
        )
    if depth.shape != rgb.shape[:2]:
        raise DataError(f"{image.depth_path}: depth is {depth.shape}, RGB image is {rgb.shape[:2]}")
    positives = read_rectangles(image.positive_path, issues)
    if len(positives) == 0:
        raise DataError(f"{image.positive_path}: no valid positive rectangle")
    negatives = (
        read_rectangles(image.negative_path, issues)
        if image.negative_path.is_file()
        else np.zeros((0, 4, 2))
    )
    return {
        "rgb": rgb,
        "depth": inpaint_missing_depth(depth),
        "positives": positives,
        "negatives": negatives,
    }


def write_cornell_image(
    root: str | Path,
    image_id: int,
    rgb: np.ndarray,
    depth: np.ndarray,
    positives: np.ndarray,
    negatives: np.ndarray,
) -> None:
    """Write one image in the Cornell layout (RGB png, depth tiff, cpos/cneg rectangle files)."""
    prefix = image_prefix(root, image_id)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    image = CornellImage(image_id, prefix)
    write_rgb(image.rgb_path, rgb)
    write_depth_tiff(image.depth_path, depth)
    write_rectangles(image.positive_path, positives)
    write_rectangles(image.negative_path, negatives)
