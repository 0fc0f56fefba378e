"""Tiny Cornell and Jacquard datasets in the real on-disk formats, with hand-chosen contents.

The files follow the real samples where a loader could notice: Cornell rectangle files are
``x y`` lines with a trailing space on all but each rectangle's last corner and ``NaN NaN`` for a
missing corner; Cornell depth TIFFs are uncompressed float32, Jacquard ones LZW float32 (stereo
depth marks failed matches with -1); Jacquard grasp files end their lines with CRLF; Cornell point
clouds are ascii PCD with the ``x y z rgb index`` fields. The images are written with Pillow, not
with the project's writers, so a reader and a writer cannot share a mistake.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

# TIFF compression tag values of the real samples.
TIFF_NONE = 1
TIFF_LZW = 5

# --- Cornell ---------------------------------------------------------------------------------

CORNELL_SHAPE = (4, 6)  # rows, columns (the real images are 480 x 640)
CORNELL_IDS = (100, 101, 1000)  # folders 01, 01 and 10

# Depth in metres; image 101 has a missing pixel (0) at row 1, column 3.
CORNELL_DEPTH = {
    100: [
        [0.70, 0.70, 0.69, 0.69, 0.70, 0.70],
        [0.70, 0.65, 0.64, 0.64, 0.65, 0.70],
        [0.70, 0.65, 0.62, 0.62, 0.65, 0.70],
        [0.70, 0.70, 0.70, 0.70, 0.70, 0.70],
    ],
    101: [
        [0.80, 0.80, 0.80, 0.80, 0.80, 0.80],
        [0.80, 0.80, 0.80, 0.00, 0.80, 0.80],
        [0.80, 0.80, 0.80, 0.80, 0.80, 0.80],
        [0.80, 0.80, 0.80, 0.80, 0.80, 0.80],
    ],
}

# Image 1000 has no depth TIFF, only its point cloud: millimetres, one point per pixel
# ``index = row * 6 + column`` except the last pixel (23), which has none.
_BACKGROUND_MM = (0.0, 250.0, 600.0)  # 650 mm from the camera
_POINTS_MM = {
    6 * 1 + 2: (360.0, 0.0, 480.0),  # 600 mm
    6 * 1 + 3: (360.0, 0.0, 480.0),
    6 * 2 + 2: (0.0, 300.0, 400.0),  # 500 mm
    6 * 2 + 3: (0.0, 300.0, 400.0),
}
CORNELL_POINT_CLOUD_MISSING = 23
PCD_HEADER_LINES = 11

CORNELL_POSITIVES = {
    100: "2 1 \n2 3 \n5 3 \n5 1\n1.5 0.25 \n1.5 2.75 \n4.5 2.75 \n4.5 0.25\n",
    101: "3.25 0.5 \n3.25 2.5 \n5.75 2.5 \n5.75 0.5\nNaN NaN \n1 3 \n2 3 \nNaN NaN\n",
    1000: "1 0.999 \n1 3 \n4 3 \n4 0.999\n",
}
CORNELL_NEGATIVES = {
    100: "0 0 \n0 1 \n1 1 \n1 0\n",
    101: "0 2 \n0 3 \n2 3 \n2 2\n4 2 \n4 3 \n6 3 \n6 2\n",
    1000: "5 0 \n5 1 \n6 1 \n6 0\n",
}
# "image_id object_id object_name background_id"; several lines per image, the first gives the name.
CORNELL_Z_TXT = "100 1 Mug 0\n100 1 Mug 0\n101 2 Scissors 3\n1000 3 Stapler 1\n1000 3 Stapler 1\n"


def cornell_rgb(image_id: int) -> np.ndarray:
    """``(4, 6, 3)`` uint8 RGB: red = 10 * row + column, green = image id % 251, blue = 200."""
    rows, cols = np.mgrid[0 : CORNELL_SHAPE[0], 0 : CORNELL_SHAPE[1]]
    rgb = np.empty((*CORNELL_SHAPE, 3), np.uint8)
    rgb[..., 0] = 10 * rows + cols
    rgb[..., 1] = image_id % 251
    rgb[..., 2] = 200
    return rgb


def cornell_folder(root: Path, image_id: int) -> Path:
    return root / f"{image_id // 100:02d}"


def write_cornell(root: str | Path) -> Path:
    """Write the tiny Cornell dataset (``<root>/NN/pcdXXXX*``, ``<root>/z.txt``); returns root."""
    root = Path(root)
    for image_id in CORNELL_IDS:
        folder = cornell_folder(root, image_id)
        folder.mkdir(parents=True, exist_ok=True)
        prefix = folder / f"pcd{image_id:04d}"
        write_png(f"{prefix}r.png", cornell_rgb(image_id))
        if image_id in CORNELL_DEPTH:
            write_float_tiff(f"{prefix}d.tiff", np.array(CORNELL_DEPTH[image_id]), TIFF_NONE)
        else:
            Path(f"{prefix}.txt").write_text(cornell_point_cloud())
        Path(f"{prefix}cpos.txt").write_text(CORNELL_POSITIVES[image_id])
        Path(f"{prefix}cneg.txt").write_text(CORNELL_NEGATIVES[image_id])
    (root / "z.txt").write_text(CORNELL_Z_TXT)
    return root


def cornell_point_cloud() -> str:
    """Image 1000's point cloud as ascii PCD (``x y z rgb index``, millimetres)."""
    n_pixels = CORNELL_SHAPE[0] * CORNELL_SHAPE[1]
    indices = [i for i in range(n_pixels) if i != CORNELL_POINT_CLOUD_MISSING]
    header = [
        "# .PCD v.7 - Point Cloud Data file format",
        "VERSION .7",
        "FIELDS x y z rgb index",
        "SIZE 4 4 4 4 4",
        "TYPE F F F F U",
        "COUNT 1 1 1 1 1",
        f"WIDTH {len(indices)}",
        "HEIGHT 1",
        "VIEWPOINT 0 0 0 1 0 0 0",
        f"POINTS {len(indices)}",
        "DATA ascii",
    ]
    assert len(header) == PCD_HEADER_LINES
    points = []
    for i in indices:
        x, y, z = _POINTS_MM.get(i, _BACKGROUND_MM)
        points.append(f"{x:g} {y:g} {z:g} 4.2108e+06 {i}")
    return "\n".join(header + points) + "\n"


# --- Jacquard --------------------------------------------------------------------------------

JACQUARD_SHAPE = (5, 5)  # the real images are 1024 x 1024
OBJECT_A = "0a1b2c3d4e5f60718293a4b5c6d7e8f9"
OBJECT_B = "f9e8d7c6b5a4938271605f4e3d2c1b0a"
# Scenes per object; scene "10" after "2" checks that scenes sort as numbers.
JACQUARD_SCENES = ((OBJECT_A, 0), (OBJECT_A, 2), (OBJECT_A, 10), (OBJECT_B, 0))

# Grasp files, "x;y;theta_degrees;opening;jaw_size" with CRLF line ends.
JACQUARD_GRASPS = {
    (OBJECT_A, 0): "2.5;2;0;3;1\r\n2.5;2;90;2;1.5\r\n",
    (OBJECT_A, 2): "2;2;45;2;1\r\n",
    (OBJECT_A, 10): "2;3;-30;2.5;1\r\n2;3;-30;2.5;2\r\n",
    (OBJECT_B, 0): "1.5;2.5;180;1;0.5\r\n",
}
JACQUARD_MASK = [
    [0, 0, 0, 0, 0],
    [0, 255, 255, 255, 0],
    [0, 255, 255, 255, 0],
    [0, 0, 255, 0, 0],
    [0, 0, 0, 0, 0],
]
# Perfect (rendered) depth in metres; the stereo depth is the same with a -1 failed match at
# row 2, column 2 and 1 mm more everywhere else.
JACQUARD_PERFECT_DEPTH = [
    [1.50, 1.50, 1.50, 1.50, 1.50],
    [1.50, 1.42, 1.41, 1.42, 1.50],
    [1.50, 1.41, 1.40, 1.41, 1.50],
    [1.50, 1.50, 1.43, 1.50, 1.50],
    [1.50, 1.50, 1.50, 1.50, 1.50],
]
STEREO_HOLE = (2, 2)


def jacquard_stereo_depth() -> np.ndarray:
    depth = np.array(JACQUARD_PERFECT_DEPTH) + 0.001
    depth[STEREO_HOLE] = -1.0
    return depth


def jacquard_rgb(scene_number: int) -> np.ndarray:
    """``(5, 5, 3)`` uint8 RGB: red = 50 * row, green = 50 * column, blue = scene number."""
    rows, cols = np.mgrid[0 : JACQUARD_SHAPE[0], 0 : JACQUARD_SHAPE[1]]
    return np.stack([50 * rows, 50 * cols, np.full_like(rows, scene_number)], axis=-1).astype(
        np.uint8
    )


def write_jacquard(root: str | Path) -> Path:
    """Write the tiny Jacquard dataset (``<root>/<object>/<k>_<object>_*``); returns root."""
    root = Path(root)
    for object_id, scene in JACQUARD_SCENES:
        folder = root / object_id
        folder.mkdir(parents=True, exist_ok=True)
        prefix = folder / f"{scene}_{object_id}"
        write_png(f"{prefix}_RGB.png", jacquard_rgb(scene))
        write_float_tiff(f"{prefix}_perfect_depth.tiff", np.array(JACQUARD_PERFECT_DEPTH), TIFF_LZW)
        write_float_tiff(f"{prefix}_stereo_depth.tiff", jacquard_stereo_depth(), TIFF_LZW)
        write_png(f"{prefix}_mask.png", np.array(JACQUARD_MASK, np.uint8))
        Path(f"{prefix}_grasps.txt").write_bytes(JACQUARD_GRASPS[object_id, scene].encode())
    return root


# --- image files -----------------------------------------------------------------------------


def write_png(path: str | Path, pixels: np.ndarray) -> None:
    """8-bit PNG: ``(H, W, 3)`` RGB or ``(H, W)`` grey."""
    Image.fromarray(np.asarray(pixels, np.uint8)).save(path, format="PNG")


def write_float_tiff(path: str | Path, depth: np.ndarray, compression: int) -> None:
    """Single-channel float32 TIFF, uncompressed (``TIFF_NONE``) or LZW (``TIFF_LZW``)."""
    codec = {TIFF_NONE: "raw", TIFF_LZW: "tiff_lzw"}[compression]
    image = Image.fromarray(np.asarray(depth, dtype="<f4"))
    image.save(path, format="TIFF", compression=codec)


def tiff_compression(path: str | Path) -> int:
    """The compression tag of a TIFF file."""
    with Image.open(path) as image:
        return int(image.tag_v2[259])
