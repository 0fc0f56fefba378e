"""Reading and writing the image files of the Cornell and Jacquard layouts (OpenCV underneath)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..errors import DataError

# TIFF tags for lossless float32 depth: Adobe deflate with the floating-point predictor.
_TIFF_DEFLATE = 8
_TIFF_FLOAT_PREDICTOR = 3
# zlib level for PNG: 6 is within a few percent of 9 in size at a tenth of the time.
_PNG_LEVEL = 6


def _imread(path: str | Path, flags: int, what: str) -> np.ndarray:
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: {what} file not found")
    img = cv2.imread(str(path), flags)
    if img is None:
        raise DataError(
            f"{path}: cannot decode {what} (corrupt or not "
            f"{'a TIFF' if what == 'depth TIFF' else 'an image'})"
        )
    return img


def read_rgb(path: str | Path) -> np.ndarray:
    """Read a colour image as ``(H, W, 3)`` uint8 in **RGB** channel order."""
    return cv2.cvtColor(_imread(path, cv2.IMREAD_COLOR, "image"), cv2.COLOR_BGR2RGB)


def read_gray(path: str | Path) -> np.ndarray:
    """Read a single-channel 8-bit image (e.g. a Jacquard mask) as ``(H, W)`` uint8."""
    return _imread(path, cv2.IMREAD_GRAYSCALE, "image")


def read_depth_tiff(path: str | Path) -> np.ndarray:
    """Read a float32 depth TIFF as ``(H, W)`` float32 (metres in Cornell and Jacquard)."""
    depth = _imread(path, cv2.IMREAD_UNCHANGED, "depth TIFF")
    if depth.ndim != 2:
        raise DataError(f"{path}: depth TIFF must have one channel, got shape {depth.shape}")
    return depth.astype(np.float32)


def write_rgb(path: str | Path, rgb: np.ndarray) -> None:
    if not cv2.imwrite(
        str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_PNG_COMPRESSION, _PNG_LEVEL]
    ):
        raise DataError(f"{path}: could not write image")


def write_gray(path: str | Path, img: np.ndarray) -> None:
    if not cv2.imwrite(str(path), img, [cv2.IMWRITE_PNG_COMPRESSION, _PNG_LEVEL]):
        raise DataError(f"{path}: could not write image")


def write_depth_tiff(path: str | Path, depth: np.ndarray) -> None:
    """Write ``(H, W)`` float32 depth losslessly (deflate + floating-point predictor)."""
    params = [
        cv2.IMWRITE_TIFF_COMPRESSION,
        _TIFF_DEFLATE,
        cv2.IMWRITE_TIFF_PREDICTOR,
        _TIFF_FLOAT_PREDICTOR,
    ]
    if not cv2.imwrite(str(path), depth.astype(np.float32), params):
        raise DataError(f"{path}: could not write depth TIFF")


def inpaint_missing_depth(depth: np.ndarray) -> np.ndarray:
    """Fill missing depth (0 or NaN) by Navier-Stokes inpainting, as GG-CNN does for Cornell."""
    depth = np.nan_to_num(depth.astype(np.float32), nan=0.0)
    missing = depth == 0
    if not missing.any():
        return depth
    if missing.all():
        raise DataError("depth image has no valid pixel")
    padded = cv2.copyMakeBorder(depth, 1, 1, 1, 1, cv2.BORDER_DEFAULT)
    mask = (padded == 0).astype(np.uint8)
    scale = float(np.abs(padded).max())
    filled = cv2.inpaint(padded / scale, mask, 1, cv2.INPAINT_NS)
    return (filled[1:-1, 1:-1] * scale).astype(np.float32)
