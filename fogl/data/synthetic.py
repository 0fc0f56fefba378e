"""A synthetic grasping benchmark written in the exact Cornell (and Jacquard) on-disk layouts.

Neither dataset can be downloaded here, so the default pipeline renders one. What it keeps from the
real data:

* **Cornell** (``write_synthetic_cornell``): 885 top-down RGB-D images of 640x480 on a white
  tabletop, ids 0100-0949 and 1000-1034 in folders ``01``-``10``, a ``z.txt`` object map, and
  ``cpos``/``cneg`` rectangle files. The object names and their image counts are the real
  dataset's, so the shipped category map gives Table I's 22 categories and counts. Each image shows
  one object drawn with its *category's* geometry, colours, depth profile and grasp convention
  (e.g. bottles are grasped across the body, cups on the rim, toothbrushes at the handle end,
  sponges squeezed lengthwise), with 3-6 positive rectangles (Cornell averages about 5).
  Several images are views (new pose) of one object instance (new size and colour).
* **Jacquard** (``write_synthetic_jacquard``): 1024x1024 scenes of CAD-like objects on a grey
  textured floor (the domain gap of the paper's Exp 3), with perfect and stereo depth, a mask, and
  Jacquard grasp lines with several jaw sizes per grasp.

Everything is deterministic from the seed: every object instance and view draws from its own
``numpy`` generator spawned from ``(seed, stream, index)``, so images do not depend on generation
order. Geometry is in raw image pixels; heights in metres above the table.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from ..errors import DataError
from .categories import load_category_map
from .cornell import write_cornell_image
from .jacquard import write_jacquard_image

CORNELL_WIDTH, CORNELL_HEIGHT = 640, 480
JACQUARD_SIZE = 1024
# Real Cornell image ids: 850 ids from 0100 and 35 from 1000.
CORNELL_IDS = tuple(range(100, 950)) + tuple(range(1000, 1035))
_STREAM_CORNELL_LAYOUT, _STREAM_INSTANCE, _STREAM_VIEW, _STREAM_JACQUARD = 1, 2, 3, 4


def _rng(seed: int, *stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, *stream]))


# ----------------------------------------------------------------------------- object model


@dataclass
class Part:
    """One primitive of an object, in the object's local frame (x = main axis, pixels).

    ``kind``: ``rect`` (half sizes ``a`` along x, ``b`` along y), ``ellipse`` (semi-axes a, b),
    ``ring`` (outer radius a, inner radius b) or ``poly`` (vertices ``points``).
    ``profile``: ``flat`` (constant height), ``round`` (a cylinder lying along local x) or
    ``dome`` (an ellipsoid cap).
    """

    kind: str
    cx: float
    cy: float
    a: float
    b: float
    colour: tuple
    height: float
    profile: str = "flat"
    angle: float = 0.0
    points: np.ndarray | None = None


@dataclass
class ObjectModel:
    parts: list[Part]
    # positive grasps in the local frame: (cx, cy, theta, opening, jaw)
    grasps: list[tuple] = field(default_factory=list)
    # whether the object looks the same after a half turn (affects nothing but pose sampling)
    symmetric: bool = False


def _palette(rng, base, spread=30):
    c = np.clip(np.array(base, dtype=float) + rng.normal(0, spread, 3), 20, 245)
    return tuple(int(v) for v in c)


def _pick(rng, options):
    return options[int(rng.integers(len(options)))]


def _opening(rng, width, margin=(1.15, 1.4), minimum=45.0):
    """Gripper opening (px) for an object part ``width`` px wide."""
    return max(minimum, width * rng.uniform(*margin) + rng.uniform(4, 10))


def _grasp(rng, x, y, theta, opening, jaw_ratio=(0.45, 0.6)):
    return (x, y, theta, opening, opening * rng.uniform(*jaw_ratio))


def _across_axis(rng, xs, width, y=0.0, axis=0.0):
    """Grasps across a part whose main axis is ``axis``, centred at positions ``xs`` along it."""
    return [_grasp(rng, x, y + rng.normal(0, 1.5), axis + math.pi / 2 + rng.normal(0, 0.06), _opening(rng, width)) for x in xs]


def _along_axis(rng, ys, length, axis=0.0):
    """Grasps whose opening runs along a part's main axis (end to end), at offsets ``ys`` across it."""
    return [_grasp(rng, rng.normal(0, 1.5), y, axis + rng.normal(0, 0.06), _opening(rng, length, (1.08, 1.18))) for y in ys]


def _positions(rng, lo, hi, n):
    return np.sort(rng.uniform(lo, hi, n))


def _n_grasps(rng):
    return int(rng.integers(3, 7))


def _n_rim_grasps(rng):
    # rims are grasped anywhere around: more positives, so the valid region is a near-continuous ring
    return int(rng.integers(6, 9))


# Colour families (RGB)
BRIGHT = [(220, 40, 40), (40, 90, 210), (40, 170, 70), (240, 200, 30), (230, 120, 20), (150, 50, 170), (20, 170, 190)]
DARK = [(30, 30, 35), (60, 60, 70), (90, 90, 100), (150, 150, 160), (40, 40, 60)]
METAL = [(170, 170, 175), (190, 185, 170), (150, 155, 160)]


def build_bottle(rng, style):
    L, W = rng.uniform(150, 205), rng.uniform(50, 70)
    body, label, cap = _palette(rng, style["colour"]), _palette(rng, _pick(rng, BRIGHT)), _palette(rng, _pick(rng, DARK))
    h = rng.uniform(0.05, 0.08)
    parts = [
        Part("rect", -0.1 * L, 0, 0.4 * L, W / 2, body, h, "round"),
        Part("rect", -0.12 * L, 0, 0.18 * L, W / 2, label, h, "round"),
        Part("ellipse", 0.3 * L, 0, 0.1 * L, 0.45 * W, body, h * 0.95, "dome"),
        Part("rect", 0.41 * L, 0, 0.08 * L, 0.2 * W, body, h * 0.75, "round"),
        Part("rect", 0.49 * L, 0, 0.035 * L, 0.26 * W, cap, h * 0.78, "round"),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.4 * L, 0.12 * L, _n_grasps(rng)), W))


def build_box(rng, style):
    L, W = rng.uniform(95, 135), rng.uniform(70, 95)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.04, 0.08)
    parts = [
        Part("rect", 0, 0, L / 2, W / 2, c, h),
        Part("rect", rng.uniform(-0.1, 0.1) * L, 0, 0.25 * L, 0.3 * W, _palette(rng, _pick(rng, BRIGHT)), h),
    ]
    # grasped end to end, along its length
    return ObjectModel(parts, _along_axis(rng, _positions(rng, -0.3 * W, 0.3 * W, _n_grasps(rng)), L), symmetric=True)


def build_cooking(rng, style):
    L, hw = rng.uniform(185, 220), rng.uniform(7, 10)
    handle, head = _palette(rng, style["colour"]), _palette(rng, _pick(rng, METAL + DARK))
    h = rng.uniform(0.015, 0.025)
    parts = [Part("rect", -0.18 * L, 0, 0.32 * L, hw, handle, h, "round")]
    if rng.random() < 0.5:
        parts.append(Part("ellipse", 0.32 * L, 0, 0.17 * L, rng.uniform(20, 27), head, h * 1.2, "dome"))
    else:
        parts.append(Part("rect", 0.3 * L, 0, 0.16 * L, rng.uniform(24, 32), head, h * 0.8))
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.42 * L, -0.05 * L, _n_grasps(rng)), 2 * hw))


def _rim_grasps(rng, radius, n, opening_range=(42, 54)):
    """Grasps on a circular rim: opening radial (across the wall) at several angular positions."""
    start = rng.uniform(0, 2 * math.pi)
    alphas = start + np.arange(n) * 2 * math.pi / n + rng.normal(0, 0.15, n)
    return [_grasp(rng, radius * math.cos(a), radius * math.sin(a), a, rng.uniform(*opening_range)) for a in alphas]


def build_cup(rng, style):
    R, t = rng.uniform(42, 58), rng.uniform(6, 10)
    c = _palette(rng, style["colour"])
    inner = tuple(int(v * 0.55) for v in c)
    h = rng.uniform(0.06, 0.09)
    parts = [
        Part("ellipse", 0, 0, R - t, R - t, inner, h * 0.25, "flat"),
        Part("ring", 0, 0, R, R - t, c, h),
    ]
    if style["name"] in ("Mug",) or rng.random() < 0.3:
        parts.append(Part("ring", R + 9, 0, 15, 8, c, h * 0.8))
    return ObjectModel(parts, _rim_grasps(rng, R - t / 2, _n_rim_grasps(rng)))


def build_fruit(rng, style):
    a = rng.uniform(32, 48)
    b = a * rng.uniform(0.78, 1.0)
    if style["name"] in ("Banana", "Ear_of_Corn", "Squash"):
        a, b = rng.uniform(70, 90), rng.uniform(22, 28)
    c = _palette(rng, style["colour"], 25)
    h = rng.uniform(0.05, 0.08) * (b / 40) ** 0.5
    parts = [
        Part("ellipse", 0, 0, a, b, c, h, "dome"),
        Part("rect", a * 0.92, 0, 5, 2.5, (90, 60, 30), h * 0.8),
    ]
    grasps = []
    for theta in rng.uniform(-math.pi / 2, math.pi / 2, _n_grasps(rng)):
        extent = 2.0 / math.sqrt((math.cos(theta) / a) ** 2 + (math.sin(theta) / b) ** 2)
        if extent > 150:  # too long to grasp lengthwise: turn the grasp across instead
            theta, extent = math.pi / 2 + rng.normal(0, 0.1), 2 * b
        grasps.append(_grasp(rng, rng.normal(0, 3), rng.normal(0, 2), theta, _opening(rng, extent, (1.1, 1.25))))
    return ObjectModel(parts, grasps, symmetric=True)


def build_shaver(rng, style):
    Lh, hw = rng.uniform(110, 140), rng.uniform(10, 13)
    c, head = _palette(rng, style["colour"]), _palette(rng, _pick(rng, DARK))
    h = rng.uniform(0.02, 0.03)
    parts = [
        Part("rect", 0, 0, Lh / 2, hw, c, h, "round"),
        Part("rect", Lh / 2 + 8, 0, 9, rng.uniform(27, 34), head, h * 1.4),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.35 * Lh, 0.2 * Lh, _n_grasps(rng)), 2 * hw))


def build_snack(rng, style):
    L, W = rng.uniform(90, 120), rng.uniform(40, 55)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.015, 0.025)
    crimp = tuple(int(v * 0.7) for v in c)
    parts = [
        Part("rect", 0, 0, L / 2 - 8, W / 2, c, h, "round"),
        Part("rect", 0, 0, L / 2 - 8, W / 8, _palette(rng, (245, 245, 245), 10), h, "round"),
        Part("rect", -L / 2 + 4, 0, 5, W / 2 + 2, crimp, h * 0.3),
        Part("rect", L / 2 - 4, 0, 5, W / 2 + 2, crimp, h * 0.3),
    ]
    # pinched at the crimped ends, along its length
    return ObjectModel(parts, _along_axis(rng, _positions(rng, -0.25 * W, 0.25 * W, _n_grasps(rng)), L), symmetric=True)


def build_sponge(rng, style):
    L, W = rng.uniform(90, 115), rng.uniform(60, 75)
    top, pad = _palette(rng, (235, 210, 60), 20), _palette(rng, (40, 140, 60), 20)
    h = rng.uniform(0.035, 0.045)
    parts = [Part("rect", 0, 0, L / 2, W / 2, top, h), Part("rect", -0.3 * L, 0, 0.2 * L, W / 2, pad, h * 1.05)]
    # squeezed lengthwise: the opening spans the sponge's length
    grasps = [_grasp(rng, rng.normal(0, 2), y, rng.normal(0, 0.05), _opening(rng, L, (1.1, 1.2))) for y in _positions(rng, -0.3 * W, 0.3 * W, _n_grasps(rng))]
    return ObjectModel(parts, grasps, symmetric=True)


def build_toothbrush(rng, style):
    L, hw = rng.uniform(170, 200), rng.uniform(6, 8)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.015, 0.02)
    parts = [
        Part("rect", 0, 0, L / 2, hw, c, h, "round"),
        Part("rect", 0.4 * L, 0, 0.09 * L, hw + 2, _palette(rng, (240, 240, 245), 10), h * 1.6),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.45 * L, -0.2 * L, _n_grasps(rng)), 2 * hw))


def build_toothpaste(rng, style):
    L, W = rng.uniform(140, 175), rng.uniform(38, 50)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.025, 0.035)
    pts = np.array([[-0.5 * L, -0.58 * W], [-0.5 * L, 0.58 * W], [0.4 * L, 0.36 * W], [0.4 * L, -0.36 * W]])
    parts = [
        Part("poly", 0, 0, 0, 0, c, h, "round", points=pts),
        Part("rect", -0.1 * L, 0, 0.15 * L, 0.3 * W, _palette(rng, (245, 245, 245), 10), h, "round"),
        Part("rect", 0.46 * L, 0, 0.06 * L, 0.3 * W, _palette(rng, _pick(rng, BRIGHT + DARK)), h * 1.1, "round"),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.1 * L, 0.3 * L, _n_grasps(rng)), 0.8 * W))


def build_can(rng, style):
    R = rng.uniform(30, 35)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.11, 0.125)
    parts = [
        Part("ellipse", 0, 0, R, R, c, h),
        Part("ring", 0, 0, R - 2, R - 6, _pick(rng, METAL), h * 1.02),
        Part("ellipse", R * 0.35, 0, 5, 3, (120, 120, 125), h * 1.02),
    ]
    grasps = [_grasp(rng, rng.normal(0, 1.5), rng.normal(0, 1.5), t, _opening(rng, 2 * R, (1.15, 1.3))) for t in rng.uniform(-math.pi / 2, math.pi / 2, _n_grasps(rng))]
    return ObjectModel(parts, grasps, symmetric=True)


def build_cap(rng, style):
    R = rng.uniform(58, 72)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.07, 0.09)
    if style["name"] == "Straw_Hat":
        brim = Part("ellipse", 0, 0, R + 28, R + 28, tuple(int(v * 0.9) for v in c), 0.012)
        parts = [brim, Part("ellipse", 0, 0, R * 0.75, R * 0.75, c, h, "dome")]
        return ObjectModel(parts, _rim_grasps(rng, R + 16, _n_rim_grasps(rng), (44, 52)))
    visor = np.array([[R * 0.55, -0.75 * R], [R + 40, -0.45 * R], [R + 48, 0], [R + 40, 0.45 * R], [R * 0.55, 0.75 * R]])
    parts = [Part("poly", 0, 0, 0, 0, tuple(int(v * 0.8) for v in c), 0.012, points=visor), Part("ellipse", 0, 0, R, R, c, h, "dome")]
    grasps = [_grasp(rng, R + rng.uniform(12, 28), y, math.pi / 2 + rng.normal(0, 0.08), rng.uniform(46, 56)) for y in rng.uniform(-0.3 * R, 0.3 * R, _n_grasps(rng))]
    return ObjectModel(parts, grasps)


def build_electronics(rng, style):
    L, W = rng.uniform(95, 135), rng.uniform(50, 70)
    body = _palette(rng, _pick(rng, DARK), 15)
    h = rng.uniform(0.015, 0.03)
    parts = [
        Part("rect", 0, 0, L / 2, W / 2, body, h),
        Part("rect", -0.12 * L, 0, 0.3 * L, 0.38 * W, _palette(rng, (40, 60, 90), 15), h * 1.02),
        Part("ellipse", 0.33 * L, 0, 0.07 * L, 0.07 * L, _palette(rng, (200, 200, 205), 15), h * 1.04),
    ]
    # held end to end, along its length
    return ObjectModel(parts, _along_axis(rng, _positions(rng, -0.3 * W, 0.3 * W, _n_grasps(rng)), L))


def build_glasses(rng, style):
    R = rng.uniform(22, 28)
    frame = _palette(rng, _pick(rng, DARK), 20)
    lens = _palette(rng, (120, 130, 140) if style["name"] != "Goggles" else (60, 110, 150), 15)
    h = rng.uniform(0.02, 0.035)
    parts = []
    for sx in (-1, 1):
        parts += [Part("ellipse", sx * (R + 6), 0, R, R * 0.85, lens, h * 0.8, "dome"), Part("ring", sx * (R + 6), 0, R + 3, R, frame, h)]
        parts.append(Part("rect", sx * (R + 6), -R * 0.25, R * 1.1, 2.5, frame, h * 1.1))
    parts.append(Part("rect", 0, -R * 0.2, 7, 3.5, frame, h))
    grasps = [_grasp(rng, rng.normal(0, 2), -R * 0.2 + rng.normal(0, 1.5), math.pi / 2 + rng.normal(0, 0.08), rng.uniform(45, 54)) for _ in range(_n_grasps(rng))]
    return ObjectModel(parts, grasps)


def build_scissors(rng, style):
    L = rng.uniform(150, 185)
    handle, blade = _palette(rng, style["colour"]), _pick(rng, METAL)
    h = rng.uniform(0.012, 0.018)
    blades = np.array([[-0.15 * L, -8], [0.5 * L, -1.5], [0.5 * L, 1.5], [-0.15 * L, 8]])
    parts = [
        Part("poly", 0, 0, 0, 0, blade, h, points=blades),
        Part("ring", -0.33 * L, -15, 18, 10, handle, h * 1.3),
        Part("ring", -0.33 * L, 15, 18, 10, handle, h * 1.3),
        Part("ellipse", -0.12 * L, 0, 4, 4, (80, 80, 85), h * 1.5),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, 0.0, 0.25 * L, _n_grasps(rng)), 14))


def build_lock(rng, style):
    hl, hw = rng.uniform(22, 28), rng.uniform(18, 22)
    body = _palette(rng, (200, 170, 60) if rng.random() < 0.6 else (160, 160, 165), 15)
    h = rng.uniform(0.025, 0.035)
    parts = [
        Part("ring", -hl - 2, 0, 0.85 * hw, 0.85 * hw - 6, _pick(rng, METAL), h * 0.6),
        Part("rect", 0, 0, hl, hw, body, h),
        Part("ellipse", hl * 0.3, 0, 3, 3, (60, 60, 60), h * 1.01),
    ]
    # squeezed from the shackle side to the bottom, along the body
    return ObjectModel(parts, _along_axis(rng, _positions(rng, -0.4 * hw, 0.4 * hw, _n_grasps(rng)), 2 * hl))


def build_pen(rng, style):
    L, hw = rng.uniform(130, 160), rng.uniform(4.5, 6.5)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.01, 0.015)
    parts = [
        Part("rect", 0, 0, L / 2, hw, _palette(rng, (235, 235, 235), 15), h, "round"),
        Part("rect", 0.36 * L, 0, 0.14 * L, hw + 1, c, h * 1.1, "round"),
        Part("rect", 0.33 * L, hw + 1.5, 0.09 * L, 1.5, c, h * 1.2),
    ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.3 * L, 0.2 * L, _n_grasps(rng)), 2 * hw))


def build_shoes(rng, style):
    L, W = rng.uniform(200, 228), rng.uniform(72, 88)
    c = _palette(rng, style["colour"])
    sole = np.array([[-0.5 * L, -0.32 * W], [-0.38 * L, -0.45 * W], [0.2 * L, -0.5 * W], [0.45 * L, -0.38 * W], [0.5 * L, 0], [0.45 * L, 0.38 * W], [0.2 * L, 0.5 * W], [-0.38 * L, 0.45 * W], [-0.5 * L, 0.32 * W]])
    if style["name"] == "Flip_Flop":
        parts = [Part("poly", 0, 0, 0, 0, c, 0.02, points=sole), Part("rect", 0.1 * L, -0.2 * W, 0.18 * L, 3, _palette(rng, _pick(rng, BRIGHT)), 0.03, angle=0.5), Part("rect", 0.1 * L, 0.2 * W, 0.18 * L, 3, _palette(rng, _pick(rng, BRIGHT)), 0.03, angle=-0.5)]
    else:
        parts = [
            Part("poly", 0, 0, 0, 0, _palette(rng, (230, 230, 225), 10), 0.03, points=sole),
            Part("ellipse", -0.02 * L, 0, 0.44 * L, 0.42 * W, c, rng.uniform(0.08, 0.1), "dome"),
            Part("ellipse", -0.28 * L, 0, 0.13 * L, 0.25 * W, tuple(int(v * 0.35) for v in c), 0.05),
        ]
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.42 * L, -0.25 * L, _n_grasps(rng)), 0.85 * W))


def build_tape(rng, style):
    R = rng.uniform(40, 52)
    r = R * rng.uniform(0.55, 0.65)
    c = _palette(rng, style["colour"])
    h = rng.uniform(0.03, 0.05)
    parts = [Part("ring", 0, 0, R, r, c, h), Part("ring", 0, 0, r + 3, r, tuple(int(v * 0.6) for v in c), h * 1.01)]
    return ObjectModel(parts, _rim_grasps(rng, (R + r) / 2, _n_rim_grasps(rng), (R - r + 22, R - r + 32)), symmetric=True)


def build_tools(rng, style):
    L = rng.uniform(160, 210)
    hw = rng.uniform(12, 16)
    handle = _palette(rng, style["colour"])
    h = rng.uniform(0.025, 0.035)
    metal_w = {"Screwdriver": 3.5, "Squeegee": 0.0}.get(style["name"], rng.uniform(5, 9))
    parts = [Part("rect", -0.28 * L, 0, 0.22 * L, hw, handle, h, "round")]
    if style["name"] == "Squeegee":
        parts.append(Part("rect", 0.2 * L, 0, 8, rng.uniform(45, 55), _pick(rng, DARK), h * 0.9))
        parts.append(Part("rect", 0.0, 0, 0.2 * L, 5, _pick(rng, METAL), h * 0.7, "round"))
    else:
        parts.append(Part("rect", 0.19 * L, 0, 0.26 * L, metal_w, _pick(rng, METAL), h * 0.5, "round"))
    return ObjectModel(parts, _across_axis(rng, _positions(rng, -0.42 * L, -0.12 * L, _n_grasps(rng)), 2 * hw))


def build_others(rng, style):
    """Categories the robots never see: bars joined into I, L, T, V or X shapes, or a disc."""
    c = _palette(rng, _pick(rng, BRIGHT + DARK + METAL))
    h = rng.uniform(0.02, 0.06)
    shape = _pick(rng, ["I", "L", "T", "V", "X", "disc"])
    if shape == "disc":
        R = rng.uniform(35, 55)
        parts = [Part("ellipse", 0, 0, R, R, c, h, "dome"), Part("ellipse", 0, 0, R * 0.4, R * 0.4, _palette(rng, _pick(rng, BRIGHT)), h * 1.02)]
        grasps = [_grasp(rng, 0, 0, t, _opening(rng, 2 * R, (1.1, 1.2))) for t in rng.uniform(-math.pi / 2, math.pi / 2, _n_grasps(rng))]
        return ObjectModel(parts, grasps, symmetric=True)
    bars = []  # (centre x, centre y, length, half width, angle); grasps go on the first bar
    length0, hw0 = rng.uniform(110, 170), rng.uniform(9, 20)
    length1, hw1 = rng.uniform(90, 150), rng.uniform(9, 20)
    if shape == "V":
        for ang in (0.4, -0.4):
            bars.append((0.5 * length0 * math.cos(ang), 0.5 * length0 * math.sin(ang), length0, hw0, ang))
    else:
        bars.append((0.0, 0.0, length0, hw0, 0.0))
        if shape == "L":
            bars.append((-length0 / 2 + hw1, length1 / 2, length1, hw1, math.pi / 2))
        elif shape == "T":
            bars.append((0.0, length1 / 2, length1, hw1, math.pi / 2))
        elif shape == "X":
            bars.append((0.0, 0.0, length1, hw1, math.pi / 2))
    parts = [Part("rect", cx, cy, length / 2, hw, c, h, "round", angle=ang) for cx, cy, length, hw, ang in bars]
    cx, cy, length, hw, ang = bars[0]
    grasps = []
    for t in _positions(rng, -0.35 * length, 0.35 * length, _n_grasps(rng)):
        grasps.append(_grasp(rng, cx + t * math.cos(ang), cy + t * math.sin(ang), ang + math.pi / 2 + rng.normal(0, 0.06), _opening(rng, 2 * hw)))
    return ObjectModel(parts, grasps)


BUILDERS = {
    "bottle": build_bottle,
    "box": build_box,
    "cooking": build_cooking,
    "cup&bowl": build_cup,
    "fruits": build_fruit,
    "shaver": build_shaver,
    "snack": build_snack,
    "sponge": build_sponge,
    "toothbrush": build_toothbrush,
    "toothpaste": build_toothpaste,
    "can": build_can,
    "home_others": build_others,
    "cap": build_cap,
    "electronics": build_electronics,
    "glasses": build_glasses,
    "scissors": build_scissors,
    "lock": build_lock,
    "pen": build_pen,
    "shoes": build_shoes,
    "tape": build_tape,
    "tools": build_tools,
    "office_others": build_others,
}
# Base colours per category (instances vary around them).
CATEGORY_COLOURS = {
    "bottle": (60, 140, 200), "box": (180, 140, 90), "cooking": (40, 40, 40), "cup&bowl": (200, 60, 60),
    "fruits": (220, 120, 40), "shaver": (40, 80, 180), "snack": (200, 40, 120), "sponge": (235, 210, 60),
    "toothbrush": (60, 170, 200), "toothpaste": (230, 230, 240), "can": (200, 30, 30), "cap": (30, 60, 140),
    "electronics": (40, 40, 45), "glasses": (30, 30, 30), "scissors": (230, 100, 30), "lock": (200, 170, 60),
    "pen": (30, 60, 200), "shoes": (120, 70, 40), "tape": (150, 150, 200), "tools": (220, 180, 30),
}
FRUIT_COLOURS = [(210, 30, 30), (240, 200, 40), (240, 140, 30), (90, 170, 40), (120, 40, 110), (200, 170, 110)]


# ----------------------------------------------------------------------------- rendering


def _part_polygon(part: Part) -> np.ndarray:
    """Outline of a part in the local frame, ``(K, 2)`` (rings: the outer circle)."""
    if part.kind == "poly":
        pts = np.asarray(part.points, dtype=float)
    elif part.kind == "rect":
        pts = np.array([[-part.a, -part.b], [part.a, -part.b], [part.a, part.b], [-part.a, part.b]])
    else:
        t = np.linspace(0, 2 * np.pi, 48, endpoint=False)
        pts = np.stack([part.a * np.cos(t), (part.a if part.kind == "ring" else part.b) * np.sin(t)], axis=1)
    c, s = math.cos(part.angle), math.sin(part.angle)
    return pts @ np.array([[c, s], [-s, c]]) + [part.cx, part.cy]


def _to_image(points: np.ndarray, pose: tuple) -> np.ndarray:
    x, y, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    return points @ np.array([[c, s], [-s, c]]) + [x, y]


_FIXED_POINT_BITS = 4


def _fill(mask: np.ndarray, polygon: np.ndarray, value: int = 1) -> None:
    pts = np.round(polygon * (1 << _FIXED_POINT_BITS)).astype(np.int32)
    cv2.fillPoly(mask, [pts], value, lineType=cv2.LINE_8, shift=_FIXED_POINT_BITS)


def render_object(model: ObjectModel, pose: tuple, background_rgb: np.ndarray, table_depth: np.ndarray, light: np.ndarray, shadow_offset=(6, 8)):
    """Render an object onto a background.

    Args:
        model: the object, local frame.
        pose: ``(x, y, phi)`` position (pixels) and rotation (radians, clockwise on screen).
        background_rgb: ``(H, W, 3)`` uint8 background (copied).
        table_depth: ``(H, W)`` float32 depth of the empty table (metres).
        light: unit 2-vector, direction of the light in the image plane (for shading).

    Returns:
        ``(rgb, depth, mask)``.
    """
    h, w = table_depth.shape
    rgb = background_rgb.astype(np.float32).copy()
    height = np.zeros((h, w), np.float32)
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
        _fill(m, _to_image(_part_polygon(part), pose))
        if part.kind == "ring":
            inner = Part("ellipse", part.cx, part.cy, part.b, part.b, part.colour, 0)
            _fill(m, _to_image(_part_polygon(inner), pose), 0)
        part_masks.append(m.astype(bool))
        mask_all |= m
    # soft shadow of the whole object on the table
    shadow = cv2.GaussianBlur(np.roll(mask_all.astype(np.float32), shadow_offset, axis=(0, 1)), (0, 0), 6)
    rgb *= (1.0 - 0.28 * shadow)[..., None]
    for part, m in zip(model.parts, part_masks):
        if not m.any():
            continue
        pc, ps = math.cos(part.angle), math.sin(part.angle)
        px = (lx[m] - part.cx) * pc + (ly[m] - part.cy) * ps
        py = -(lx[m] - part.cx) * ps + (ly[m] - part.cy) * pc
        if part.profile == "round":
            half = part.b if part.kind == "rect" else max(np.abs(py).max(), 1e-3)
            rel = np.sqrt(np.clip(1 - (py / half) ** 2, 0.09, 1))
            slope = -py / half
            normal_dir = np.stack([-ps * slope, pc * slope], axis=-1)  # local-y direction in image frame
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
        height[m] = top  # later parts lie on top (a cup's rim, a shoe's opening, a bottle's label)
    rgb = np.clip(rgb, 0, 255).astype(np.uint8)
    depth = (table_depth - height).astype(np.float32)
    return rgb, depth, mask_all.astype(bool)


def _smooth_noise(rng, shape, scale, amplitude):
    """Low-frequency noise (compresses well, looks like uneven light or texture)."""
    small = rng.normal(0, 1, (max(2, shape[0] // scale), max(2, shape[1] // scale))).astype(np.float32)
    return cv2.resize(small, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC) * amplitude


def cornell_background(rng) -> tuple[np.ndarray, np.ndarray]:
    """White tabletop (RGB uint8) with gentle vignetting, and its depth (a slightly tilted plane, metres)."""
    h, w = CORNELL_HEIGHT, CORNELL_WIDTH
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    base = rng.uniform(212, 238)
    vignette = 1.0 - 0.08 * (((xs - w / 2) / w) ** 2 + ((ys - h / 2) / h) ** 2) * 4
    tone = base * vignette + _smooth_noise(rng, (h, w), 80, 2.0)
    tint = np.array([rng.uniform(0.98, 1.0), rng.uniform(0.98, 1.0), rng.uniform(0.96, 1.0)], np.float32)
    rgb = np.clip(tone[..., None] * tint, 0, 255).astype(np.uint8)
    d0 = rng.uniform(0.62, 0.7)
    depth = d0 + rng.uniform(-2e-5, 2e-5) * (xs - w / 2) + rng.uniform(4e-5, 8e-5) * (ys - h / 2)
    return rgb, depth.astype(np.float32)


def _instance_style(category: str, name: str, rng) -> dict:
    base = CATEGORY_COLOURS.get(category, (150, 150, 150))
    if category == "fruits":
        base = FRUIT_COLOURS[int(rng.integers(len(FRUIT_COLOURS)))]
    elif category not in ("sponge", "toothpaste", "electronics", "glasses") and rng.random() < 0.35:
        base = BRIGHT[int(rng.integers(len(BRIGHT)))]
    return {"name": name, "colour": base}


def _negatives(rng, positives: np.ndarray, n: int) -> np.ndarray:
    """Negative rectangles: the positives turned by a large angle or shifted off the object."""
    from ..grasp import grasps_to_rectangles, rectangles_to_grasps

    g = rectangles_to_grasps(positives)[rng.integers(len(positives), size=n)].copy()
    turn = rng.random(n) < 0.5
    g[turn, 2] += rng.uniform(np.pi / 3, 2 * np.pi / 3, turn.sum())
    g[~turn, :2] += rng.normal(0, 60, ((~turn).sum(), 2))
    return grasps_to_rectangles(g)


@dataclass(frozen=True)
class CornellImagePlan:
    image_id: int
    object_id: int
    object_name: str
    category: str
    view: int


def plan_cornell(object_images: dict[str, int], category_of: dict[str, str], seed: int, views_per_object: int) -> list[CornellImagePlan]:
    """Assign object instances and views to the Cornell image ids (like Cornell: views of one object are consecutive)."""
    if sum(object_images.values()) != len(CORNELL_IDS):
        raise DataError(f"the object list has {sum(object_images.values())} images; the Cornell layout has {len(CORNELL_IDS)} ids")
    rng = _rng(seed, _STREAM_CORNELL_LAYOUT)
    instances = []
    for name in sorted(object_images):
        n = object_images[name]
        for k in range(math.ceil(n / views_per_object)):
            instances.append((name, min(views_per_object, n - k * views_per_object)))
    order = rng.permutation(len(instances))
    plans, ids = [], iter(CORNELL_IDS)
    for object_id, idx in enumerate(order, start=1):
        name, n_views = instances[idx]
        for view in range(n_views):
            plans.append(CornellImagePlan(next(ids), object_id, name, category_of[name], view))
    return plans


def render_cornell_image(plan: CornellImagePlan, seed: int) -> dict:
    """Render one Cornell-layout image: ``rgb``, ``depth``, ``positives``, ``negatives`` (raw pixels)."""
    from ..grasp import grasps_to_rectangles

    inst_rng = _rng(seed, _STREAM_INSTANCE, plan.object_id)
    view_rng = _rng(seed, _STREAM_VIEW, plan.image_id)
    style = _instance_style(plan.category, plan.object_name, inst_rng)
    model = BUILDERS[plan.category](inst_rng, style)
    bg, table = cornell_background(view_rng)
    pose = (CORNELL_WIDTH / 2 + view_rng.normal(0, 25), CORNELL_HEIGHT / 2 + view_rng.normal(0, 20), view_rng.uniform(-math.pi, math.pi))
    light_angle = view_rng.uniform(0, 2 * math.pi)
    rgb, depth, _ = render_object(model, pose, bg, table, np.array([math.cos(light_angle), math.sin(light_angle)], np.float32))
    local = np.array(model.grasps, dtype=np.float64)
    x, y, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    world = local.copy()
    world[:, 0] = x + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = y + s * local[:, 0] + c * local[:, 1]
    world[:, 2] = local[:, 2] + phi
    positives = grasps_to_rectangles(world)
    negatives = _negatives(view_rng, positives, int(view_rng.integers(2, 5)))
    return {"rgb": rgb, "depth": depth, "positives": positives, "negatives": negatives}


def _parallel_map(fn, jobs: list, workers: int, progress=None) -> None:
    """Run ``fn`` over ``jobs`` in ``workers`` processes (each job writes its own files)."""
    if workers <= 1:
        for job in progress(jobs) if progress else jobs:
            fn(job)
        return
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(workers) as pool:
        results = pool.imap_unordered(fn, jobs, chunksize=8)
        for _ in progress(results) if progress else results:
            pass


def _write_cornell_job(job) -> None:
    out_dir, plan, seed = job
    img = render_cornell_image(plan, seed)
    write_cornell_image(out_dir, plan.image_id, img["rgb"], img["depth"], img["positives"], img["negatives"])


def _write_jacquard_job(job) -> None:
    out_dir, i, k, seed = job
    scene = render_jacquard_scene(i, k, seed)
    write_jacquard_image(out_dir, f"synthetic{i:05d}", k, scene["rgb"], scene["perfect"], scene["stereo"], scene["mask"], scene["grasps"])


def write_cornell_plans(out_dir: str | Path, plans: list[CornellImagePlan], seed: int, workers: int = 1, progress=None) -> None:
    """Render and write the given images, and the ``z.txt`` object map listing them."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    _parallel_map(_write_cornell_job, [(out_dir, plan, seed) for plan in plans], workers, progress)
    # background ids only keep the z.txt format; no background images are written
    lines = [f"{p.image_id} {p.object_id} {p.object_name} {p.object_id % 10}" for p in plans]
    (out_dir / "z.txt").write_text("\n".join(lines) + "\n")


def default_cornell_plan(seed: int, views_per_object: int) -> list[CornellImagePlan]:
    """The plan of the full 885-image synthetic Cornell set (real object names and counts)."""
    import csv

    from .categories import DEFAULT_MAP

    with DEFAULT_MAP.open(newline="") as f:
        object_images = {r["object_name"]: int(r["cornell_images"]) for r in csv.DictReader(f)}
    mapping = load_category_map(DEFAULT_MAP)
    return plan_cornell(object_images, {n: mapping[n].category for n in object_images}, seed, views_per_object)


def write_synthetic_cornell(out_dir: str | Path, seed: int, views_per_object: int, workers: int = 1, progress=None) -> list[CornellImagePlan]:
    """Write the synthetic Cornell-layout dataset (885 images + ``z.txt``) into ``out_dir``."""
    plans = default_cornell_plan(seed, views_per_object)
    write_cornell_plans(out_dir, plans, seed, workers, progress)
    return plans


# ----------------------------------------------------------------------------- Jacquard


def jacquard_background(rng) -> tuple[np.ndarray, np.ndarray]:
    """Grey concrete-like floor (unlike Cornell's white table) and a flat depth plane."""
    n = JACQUARD_SIZE
    tone = rng.uniform(160, 190) + _smooth_noise(rng, (n, n), 64, 3.0) + _smooth_noise(rng, (n, n), 160, 6.0)
    rgb = np.clip(np.stack([tone, tone * 0.99, tone * 0.97], axis=-1), 0, 255).astype(np.uint8)
    depth = np.full((n, n), rng.uniform(1.45, 1.6), np.float32)
    return rgb, depth


def build_jacquard_object(rng) -> ObjectModel:
    """CAD-like objects: lattices of bars, rings, plates with holes, capsules (1024 px scale)."""
    c = _palette(rng, (200, 200, 200) if rng.random() < 0.5 else _pick(rng, BRIGHT), 25)
    h = rng.uniform(0.02, 0.08)
    kind = _pick(rng, ["lattice", "ring", "plate", "bar"])
    parts, grasps = [], []

    def bar(cx, cy, length, hw, ang, grasp_n):
        parts.append(Part("rect", cx, cy, length / 2, hw, c, h, "flat", angle=ang))
        u = np.array([math.cos(ang), math.sin(ang)])
        for t in rng.uniform(-0.4 * length, 0.4 * length, grasp_n):
            p = np.array([cx, cy]) + t * u
            grasps.append((p[0], p[1], ang + math.pi / 2, _opening(rng, 2 * hw, (1.2, 1.5), 60.0), 0.0))

    if kind == "lattice":
        hw = rng.uniform(28, 40)
        L = rng.uniform(300, 420)
        for sy in (-1, 1):
            bar(0, sy * L * 0.22, L, hw, 0.0, 2)
        for k in range(int(rng.integers(2, 4))):
            bar(-L * 0.35 + k * L * 0.35, 0, L * 0.6, hw, math.pi / 2, 1)
    elif kind == "ring":
        R = rng.uniform(120, 200)
        t = rng.uniform(45, 70)
        parts.append(Part("ring", 0, 0, R, R - t, c, h))
        for a in rng.uniform(0, 2 * math.pi, 5):
            grasps.append(((R - t / 2) * math.cos(a), (R - t / 2) * math.sin(a), a, _opening(rng, t, (1.2, 1.4), 60.0), 0.0))
    elif kind == "plate":
        L, W = rng.uniform(280, 420), rng.uniform(120, 180)
        parts.append(Part("rect", 0, 0, L / 2, W / 2, c, h))
        parts.append(Part("ellipse", 0, 0, W * 0.25, W * 0.25, (30, 30, 30), h * 0.2))
        for x in rng.uniform(-0.4 * L, 0.4 * L, 5):
            grasps.append((x, 0.0, math.pi / 2, _opening(rng, W, (1.1, 1.25), 60.0), 0.0))
    else:
        bar(0, 0, rng.uniform(320, 460), rng.uniform(30, 55), 0.0, 5)
    return ObjectModel(parts, grasps)


# Simulated stereo depth: low-frequency error (metres) and depth quantisation step (metres).
STEREO_NOISE_M = 0.0015
STEREO_STEP_M = 0.002


def render_jacquard_scene(object_index: int, scene: int, seed: int) -> dict:
    from ..grasp import wrap_angle

    obj_rng = _rng(seed, _STREAM_JACQUARD, object_index)
    view_rng = _rng(seed, _STREAM_JACQUARD, object_index, scene + 1)
    model = build_jacquard_object(obj_rng)
    bg, floor = jacquard_background(view_rng)
    n = JACQUARD_SIZE
    pose = (n / 2 + view_rng.normal(0, 40), n / 2 + view_rng.normal(0, 40), view_rng.uniform(-math.pi, math.pi))
    light_angle = view_rng.uniform(0, 2 * math.pi)
    rgb, perfect, mask = render_object(model, pose, bg, floor, np.array([math.cos(light_angle), math.sin(light_angle)], np.float32), shadow_offset=(10, 14))
    # simulated stereo: smooth distortion, quantisation, and failed matches (-1) along edges
    stereo = perfect + _smooth_noise(view_rng, perfect.shape, 128, STEREO_NOISE_M)
    stereo = np.round(stereo / STEREO_STEP_M) * STEREO_STEP_M
    edges = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_GRADIENT, np.ones((5, 5), np.uint8)).astype(bool)
    holes = edges & (_smooth_noise(view_rng, perfect.shape, 16, 1.0) > 0.6)
    stereo = np.where(holes, -1.0, stereo).astype(np.float32)
    x, y, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    lines = []
    for gx, gy, theta, opening, _ in model.grasps:
        wx, wy = x + c * gx - s * gy, y + s * gx + c * gy
        for jaw in opening * np.array([0.5, 1.0, 1.5]):  # Jacquard lists several jaw sizes per grasp
            lines.append((wx, wy, float(wrap_angle(theta + phi)), opening, jaw))
    return {"rgb": rgb, "perfect": perfect, "stereo": stereo, "mask": mask, "grasps": np.array(lines)}


def write_synthetic_jacquard(out_dir: str | Path, seed: int, objects: int, scenes_per_object: int, workers: int = 1, progress=None) -> int:
    """Write ``objects x scenes_per_object`` Jacquard-layout scenes into ``out_dir``; returns the count."""
    jobs = [(Path(out_dir), i, k, seed) for i in range(objects) for k in range(scenes_per_object)]
    _parallel_map(_write_jacquard_job, jobs, workers, progress)
    return len(jobs)


def directory_size_bytes(path: str | Path) -> int:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())


def clear_dir(path: str | Path) -> None:
    if Path(path).exists():
        shutil.rmtree(path)
