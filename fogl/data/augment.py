"""Network inputs and train-time augmentation (random crop, zoom, rotation), batched in torch.

Network input: a ``(B, 4, S, S)`` float32 tensor with channels ``(depth, R, G, B)`` (GR-ConvNet's
order): prepared depth as stored, RGB scaled to [0, 1] minus its per-image mean (GG-CNN's
normalisation). :func:`network_input` is the deterministic evaluation transform.

Augmentation draws, per image, a rotation about the image centre, a zoom about the centre and a
shift (the random crop), composes them into one affine map ``M`` (pixel coordinates, see
:mod:`fogl.grasp.rectangles`), resamples the image with it (bilinear, edges extended) and moves the
image's rectangles with the same ``M``. All draws come from a caller-provided ``numpy`` generator,
so a seeded generator gives the same batch every time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from ..grasp import compose, rotation_matrix, transform_rectangles, translation_matrix


@dataclass(frozen=True)
class AugmentConfig:
    rotation_deg: float  # rotations uniform in [-rotation_deg, rotation_deg]
    zoom_min: float  # zoom factors uniform in [zoom_min, zoom_max]; > 1 enlarges the object
    zoom_max: float
    shift_px: float  # shifts uniform in [-shift_px, shift_px] along x and y (working pixels)

    @property
    def enabled(self) -> bool:
        return (
            self.rotation_deg > 0 or self.zoom_min != 1 or self.zoom_max != 1 or self.shift_px > 0
        )


def network_input(rgb: np.ndarray | torch.Tensor, depth: np.ndarray | torch.Tensor) -> torch.Tensor:
    """``(B, 4, S, S)`` float32 input from prepared ``rgb (B, 3, S, S) uint8`` and
    ``depth (B, 1, S, S)``."""
    rgb_t = torch.as_tensor(rgb).float() / 255.0
    rgb_t = rgb_t - rgb_t.mean(dim=(1, 2, 3), keepdim=True)
    return torch.cat([torch.as_tensor(depth).float(), rgb_t], dim=1)


def zoom_matrix(z: float, centre) -> np.ndarray:
    cx, cy = float(centre[0]), float(centre[1])
    return np.array([[z, 0.0, cx - z * cx], [0.0, z, cy - z * cy]])


def random_affines(n: int, size: int, cfg: AugmentConfig, rng: np.random.Generator) -> np.ndarray:
    """``(n, 2, 3)`` augmentation maps for ``size x size`` images (pixel coordinates)."""
    centre = ((size - 1) / 2.0, (size - 1) / 2.0)
    angles = rng.uniform(-1, 1, n) * math.radians(cfg.rotation_deg)
    zooms = rng.uniform(cfg.zoom_min, cfg.zoom_max, n)
    shifts = rng.uniform(-1, 1, (n, 2)) * cfg.shift_px
    return np.stack(
        [
            compose(
                translation_matrix(*shifts[i]),
                rotation_matrix(angles[i], centre),
                zoom_matrix(zooms[i], centre),
            )
            for i in range(n)
        ]
    )


def _inverse(m: np.ndarray) -> np.ndarray:
    a = np.linalg.inv(m[:, :2])
    return np.concatenate([a, (-a @ m[:, 2])[:, None]], axis=1)


def warp_images(images: torch.Tensor, matrices: np.ndarray) -> torch.Tensor:
    """Resample ``(B, C, S, S)`` images so that content at ``p`` moves to ``M p`` (bilinear, edges
    extended)."""
    b, _, h, w = images.shape
    # grid_sample wants, per output pixel, the source location in [-1, 1] coordinates
    # (align_corners=False: x_norm = (2x + 1) / W - 1 for pixel-centre coordinate x).
    to_norm = np.array([[2.0 / w, 0.0, 1.0 / w - 1.0], [0.0, 2.0 / h, 1.0 / h - 1.0]])
    from_norm = _inverse(to_norm)
    theta = np.stack([compose(to_norm, _inverse(m), from_norm) for m in matrices])
    grid = F.affine_grid(
        torch.as_tensor(theta, dtype=images.dtype, device=images.device),
        list(images.shape),
        align_corners=False,
    )
    return F.grid_sample(images, grid, mode="bilinear", padding_mode="border", align_corners=False)


def augment_batch(
    inputs: torch.Tensor, rectangles: np.ndarray, cfg: AugmentConfig, rng: np.random.Generator
) -> tuple[torch.Tensor, np.ndarray]:
    """Augment network inputs and their rectangles together.

    Args:
        inputs: ``(B, 4, S, S)`` network inputs (see :func:`network_input`).
        rectangles: ``(B, G, 4, 2)`` positive rectangles in working pixels (NaN padding kept).
        rng: the draws' source (seeded by the caller).

    Returns:
        augmented inputs and rectangles, same shapes.
    """
    if not cfg.enabled:
        return inputs, rectangles
    matrices = random_affines(len(inputs), inputs.shape[-1], cfg, rng)
    moved = np.stack([transform_rectangles(r, m) for r, m in zip(rectangles, matrices)]).astype(
        np.float32
    )
    return warp_images(inputs, matrices), moved
