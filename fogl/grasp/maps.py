"""GR-ConvNet grasp maps: encoding positive rectangles into targets, decoding predictions.

Maps are ``(B, 1, H, W)`` float tensors on the image grid (pixel centres at integer ``(x, y)``,
see :mod:`fogl.grasp.rectangles`):

* ``quality``  1 inside the centre third of a positive rectangle, else 0;
* ``cos2``, ``sin2``  cos(2 theta) and sin(2 theta) of that rectangle's grasp angle (0 outside);
* ``width``   the rectangle's opening in pixels divided by ``width_scale`` (0 outside).

The "centre third" (GG-CNN's compact polygon) is the part of the rectangle within ``opening / 6``
of its centre along the opening direction, over the full jaw size. Where rectangles overlap, the
one listed last wins, as in GG-CNN.

Decoding (GR-ConvNet's post-processing) Gaussian-filters the quality map, takes its peaks in order
of filtered quality, and reads ``theta = atan2(sin2, cos2) / 2`` and the opening at each peak; the
jaw size is ``jaw_ratio * opening`` (GG-CNN's convention: half the opening).
"""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F

from .rectangles import CX, CY, JAW, OPENING, THETA

# A Gaussian kernel is truncated at this many standard deviations (scipy/skimage default).
GAUSSIAN_TRUNCATE = 4.0


def encode_grasp_maps(
    grasps: torch.Tensor, valid: torch.Tensor, height: int, width: int, width_scale: float
) -> torch.Tensor:
    """Target maps from positive grasps.

    Args:
        grasps: ``(B, G, 5)`` grasps ``(cx, cy, theta, opening, jaw)`` in pixels / radians.
        valid: ``(B, G)`` bool, False for padding rows.
        height, width: map size in pixels.
        width_scale: openings are divided by this (pixels) so the width map is O(1).

    Returns:
        ``(B, 4, H, W)`` float32 tensor: quality, cos 2theta, sin 2theta, width.
    """
    b, g, _ = grasps.shape
    dtype = torch.float32
    grasps = grasps.to(dtype)
    ys = torch.arange(height, dtype=dtype).view(1, 1, height, 1)
    xs = torch.arange(width, dtype=dtype).view(1, 1, 1, width)
    cx = grasps[..., CX].view(b, g, 1, 1)
    cy = grasps[..., CY].view(b, g, 1, 1)
    theta = grasps[..., THETA].view(b, g, 1, 1)
    cos_t, sin_t = torch.cos(theta), torch.sin(theta)
    dx, dy = xs - cx, ys - cy
    along_opening = dx * cos_t + dy * sin_t
    along_jaw = -dx * sin_t + dy * cos_t
    inside = (along_opening.abs() <= grasps[..., OPENING].view(b, g, 1, 1) / 6.0) & (
        along_jaw.abs() <= grasps[..., JAW].view(b, g, 1, 1) / 2.0
    )
    inside &= valid.view(b, g, 1, 1)
    # Last listed rectangle wins: pick the highest index covering each pixel.
    order = torch.arange(1, g + 1, dtype=torch.int64).view(1, g, 1, 1)
    winner = (inside.to(torch.int64) * order).amax(dim=1)  # (B, H, W), 0 = none
    covered = winner > 0
    idx = (winner - 1).clamp(min=0)
    picked = torch.gather(grasps, 1, idx.view(b, -1, 1).expand(-1, -1, 5)).view(b, height, width, 5)
    q = covered.to(dtype)
    two_theta = 2.0 * picked[..., THETA]
    maps = torch.stack(
        [
            q,
            torch.cos(two_theta) * q,
            torch.sin(two_theta) * q,
            picked[..., OPENING] / width_scale * q,
        ],
        dim=1,
    )
    return maps


def gaussian_kernel1d(sigma: float) -> torch.Tensor:
    radius = max(1, int(math.ceil(GAUSSIAN_TRUNCATE * sigma)))
    x = torch.arange(-radius, radius + 1, dtype=torch.float32)
    k = torch.exp(-0.5 * (x / sigma) ** 2)
    return k / k.sum()


def gaussian_filter(maps: torch.Tensor, sigma: float) -> torch.Tensor:
    """Separable Gaussian blur of ``(B, C, H, W)`` maps, edges replicated; ``sigma`` in pixels (0 =
    none)."""
    if sigma <= 0:
        return maps
    k = gaussian_kernel1d(sigma).to(maps.dtype)
    r = (len(k) - 1) // 2
    c = maps.shape[1]
    x = F.pad(maps, (r, r, 0, 0), mode="replicate")
    x = F.conv2d(x, k.view(1, 1, 1, -1).expand(c, 1, 1, -1), groups=c)
    x = F.pad(x, (0, 0, r, r), mode="replicate")
    return F.conv2d(x, k.view(1, 1, -1, 1).expand(c, 1, -1, 1), groups=c)


def decode_grasp_maps(
    maps: torch.Tensor,
    num_grasps: int,
    quality_sigma_px: float,
    width_scale: float,
    jaw_ratio: float,
    peak_distance_px: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Ranked grasps from predicted maps.

    Args:
        maps: ``(B, 4, H, W)`` predicted quality, cos 2theta, sin 2theta, width (as encoded).
        num_grasps: how many grasps to return per image, best first.
        quality_sigma_px: Gaussian sigma applied to the quality map before peak picking (pixels).
        width_scale: the encoding's width normalisation (pixels).
        jaw_ratio: jaw size as a fraction of the opening.
        peak_distance_px: peaks closer than this (Chebyshev distance, pixels) are suppressed.

    Returns:
        ``grasps`` ``(B, K, 5)`` float64 ``(cx, cy, theta, opening, jaw)`` and ``scores`` ``(B, K)``
        filtered quality at each peak, ``K = min(num_grasps, H * W)``.
    """
    with torch.no_grad():
        maps = maps.detach().float()
        b, _, h, w = maps.shape
        q = gaussian_filter(maps[:, :1], quality_sigma_px)[:, 0]
        if num_grasps > 1:
            k = 2 * peak_distance_px + 1
            pooled = F.max_pool2d(q[:, None], k, stride=1, padding=peak_distance_px)[:, 0]
            ranked = torch.where(q >= pooled, q, torch.full_like(q, -torch.inf))
        else:
            ranked = q
        k = min(num_grasps, h * w)
        scores, flat = ranked.view(b, -1).topk(k, dim=1)
        # Where fewer peaks than requested exist, fall back to the filtered quality itself.
        fallback_scores, fallback_flat = q.view(b, -1).topk(k, dim=1)
        missing = ~torch.isfinite(scores)
        flat = torch.where(missing, fallback_flat, flat)
        scores = torch.where(missing, fallback_scores, scores)
        ys, xs = flat // w, flat % w
        cos2 = maps[:, 1].reshape(b, -1).gather(1, flat)
        sin2 = maps[:, 2].reshape(b, -1).gather(1, flat)
        opening = maps[:, 3].reshape(b, -1).gather(1, flat).clamp(min=0) * width_scale
        theta = 0.5 * torch.atan2(sin2, cos2)
        grasps = torch.stack([xs.float(), ys.float(), theta, opening, opening * jaw_ratio], dim=-1)
    g = grasps.double().numpy()
    g[..., THETA] = (g[..., THETA] + np.pi / 2) % np.pi - np.pi / 2
    return g, scores.double().numpy()
