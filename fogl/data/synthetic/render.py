"""The rasteriser: an object model drawn onto a background as RGB, depth and mask images."""

from __future__ import annotations

import math

import cv2
import numpy as np

from .shapes import ObjectModel, Part, part_polygon, to_image

# Polygon vertices are rounded to 1/16 px, so outlines keep their sub-pixel position.
_FIXED_POINT_BITS = 4


def _fill(mask: np.ndarray, polygon: np.ndarray, value: int = 1) -> None:
    pts = np.round(polygon * (1 << _FIXED_POINT_BITS)).astype(np.int32)
    cv2.fillPoly(mask, [pts], value, lineType=cv2.LINE_8, shift=_FIXED_POINT_BITS)


def render_object(
    model: ObjectModel,
    pose: tuple,
    background_rgb: np.ndarray,
    table_depth: np.ndarray,
    light: np.ndarray,
    shadow_offset=(6, 8),
    shadow_sigma: float = 6.0,
):
    """Render an object onto a background.

    Args:
        model: the object, local frame.
        pose: ``(x, y, phi)`` position (pixels) and rotation (radians, clockwise on screen).
        background_rgb: ``(H, W, 3)`` uint8 background (copied).
        table_depth: ``(H, W)`` float32 depth of the empty table (metres).
        light: unit 2-vector, direction of the light in the image plane (for shading).
        shadow_offset: ``(rows, columns)`` the shadow falls away from the object (pixels).
        shadow_sigma: blur of the shadow's edge (pixels).

    Returns:
        ``(rgb, depth, mask)``: ``(H, W, 3)`` uint8, ``(H, W)`` float32 metres, ``(H, W)`` bool.
    """
    h, w = table_depth.shape
    rgb = background_rgb.astype(np.float32).copy()  # (H, W, 3)
    height = np.zeros((h, w), np.float32)  # above the table, metres
    mask_all = np.zeros((h, w), np.uint8)
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    x0, y0, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    # local coordinates of every pixel (computed once per object)
    lx = (xs - x0) * c + (ys - y0) * s
    ly = -(xs - x0) * s + (ys - y0) * c
    part_masks = []
    for part in model.parts:
        m = np.zeros((h, w), np.uint8)
        _fill(m, to_image(part_polygon(part), pose))
        if part.kind == "ring":
            inner = Part("ellipse", part.cx, part.cy, part.b, part.b, part.colour, 0)
            _fill(m, to_image(part_polygon(inner), pose), 0)
        part_masks.append(m.astype(bool))
        mask_all |= m
    # soft shadow of the whole object on the table
    shifted = np.roll(mask_all.astype(np.float32), shadow_offset, axis=(0, 1))
    shadow = cv2.GaussianBlur(shifted, (0, 0), shadow_sigma)
    rgb *= (1.0 - 0.28 * shadow)[..., None]
    for part, m in zip(model.parts, part_masks):
        if not m.any():
            continue
        # the part's pixels in the part's own frame, (N,) each
        pc, ps = math.cos(part.angle), math.sin(part.angle)
        px = (lx[m] - part.cx) * pc + (ly[m] - part.cy) * ps
        py = -(lx[m] - part.cx) * ps + (ly[m] - part.cy) * pc
        # rel: height as a fraction of the part's, (N,); normal_dir: in-plane normal, (N, 2)
        if part.profile == "round":
            half = part.b if part.kind == "rect" else max(np.abs(py).max(), 1e-3)
            rel = np.sqrt(np.clip(1 - (py / half) ** 2, 0.09, 1))
            slope = -py / half
            # local-y direction in image frame
            normal_dir = np.stack([-ps * slope, pc * slope], axis=-1)
        elif part.profile == "dome":
            r2 = (px / part.a) ** 2 + (py / max(part.b, 1e-3)) ** 2
            rel = np.sqrt(np.clip(1 - r2, 0.09, 1))
            normal_dir = np.stack([px / part.a, py / max(part.b, 1e-3)], axis=-1)
        else:
            rel = np.ones_like(px)
            normal_dir = np.zeros((len(px), 2), np.float32)
        top = part.height * rel
        # rotate the in-plane normal into image coordinates and shade (Lambert-like)
        nd = normal_dir @ np.array([[c, s], [-s, c]], dtype=np.float32)
        shade = 0.78 + 0.22 * rel - 0.18 * (nd @ light)
        colour = np.asarray(part.colour, np.float32)
        rgb[m] = np.clip(colour[None] * shade[:, None], 0, 255)
        # later parts lie on top (a cup's rim, a shoe's opening, a bottle's label)
        height[m] = top
    rgb = np.clip(rgb, 0, 255).astype(np.uint8)
    depth = (table_depth - height).astype(np.float32)
    return rgb, depth, mask_all.astype(bool)


def smooth_noise(rng, shape: tuple, scale: int, amplitude: float) -> np.ndarray:
    """Low-frequency noise, ``shape`` float32 (compresses well, looks like uneven light or
    texture): a normal grid ``scale`` times coarser, upsampled."""
    coarse = (max(2, shape[0] // scale), max(2, shape[1] // scale))
    small = rng.normal(0, 1, coarse).astype(np.float32)
    return cv2.resize(small, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC) * amplitude
