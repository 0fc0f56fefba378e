"""The synthetic Jacquard-layout set: CAD-like objects on a grey floor, written as Jacquard scenes.

Square scenes on a grey textured floor (unlike Cornell's white table: the domain gap of the
paper's Exp 3), with perfect and stereo depth, a mask, and Jacquard grasp lines with several jaw
sizes per grasp. Objects and scenes are drawn in Jacquard's 1024 px frame; a scene rendered at
``size`` px is the same scene with every length scaled by ``size / 1024`` (the random draws do not
depend on the size), so a small render is the large one seen at a lower resolution.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from ...grasp import wrap_angle
from ..jacquard import FRAME_PX, write_jacquard_image
from . import streams
from .categories import BRIGHT
from .grasps import opening
from .output import parallel_map
from .render import render_object, smooth_noise
from .shapes import ObjectModel, Part, choose, vary_colour

JACQUARD_SIZE = FRAME_PX  # the real dataset's image size, px: the lengths below are drawn in it
# Simulated stereo depth: low-frequency error (metres) and depth quantisation step (metres).
STEREO_NOISE_M = 0.0015
STEREO_STEP_M = 0.002


def _px(length: float, scale: float) -> int:
    """A length of the 1024 px frame in pixels of a render at ``scale``, at least 1."""
    return max(1, round(length * scale))


def jacquard_background(rng, size: int = JACQUARD_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Grey concrete-like floor, ``(N, N, 3)`` uint8, and a flat depth plane, ``(N, N)`` float32
    (``N = size``)."""
    n, k = size, size / JACQUARD_SIZE
    tone = (
        rng.uniform(160, 190)
        + smooth_noise(rng, (n, n), _px(64, k), 3.0)
        + smooth_noise(rng, (n, n), _px(160, k), 6.0)
    )
    rgb = np.clip(np.stack([tone, tone * 0.99, tone * 0.97], axis=-1), 0, 255).astype(np.uint8)
    depth = np.full((n, n), rng.uniform(1.45, 1.6), np.float32)
    return rgb, depth


def build_jacquard_object(rng) -> ObjectModel:
    """CAD-like objects: lattices of bars, rings, plates with a hole, single bars (1024 px scale).

    Grasps have no jaw size here: the scene lists several per grasp.
    """
    c = vary_colour(rng, (200, 200, 200) if rng.random() < 0.5 else choose(rng, BRIGHT), 25)
    h = rng.uniform(0.02, 0.08)
    kind = choose(rng, ["lattice", "ring", "plate", "bar"])
    parts, grasps = [], []

    def bar(cx, cy, length, hw, ang, grasp_n):
        parts.append(Part("rect", cx, cy, length / 2, hw, c, h, "flat", angle=ang))
        u = np.array([math.cos(ang), math.sin(ang)])
        for t in rng.uniform(-0.4 * length, 0.4 * length, grasp_n):
            p = np.array([cx, cy]) + t * u
            grasps.append(
                (p[0], p[1], ang + math.pi / 2, opening(rng, 2 * hw, (1.2, 1.5), 60.0), 0.0)
            )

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
            r = R - t / 2
            grasps.append(
                (r * math.cos(a), r * math.sin(a), a, opening(rng, t, (1.2, 1.4), 60.0), 0.0)
            )
    elif kind == "plate":
        L, W = rng.uniform(280, 420), rng.uniform(120, 180)
        parts.append(Part("rect", 0, 0, L / 2, W / 2, c, h))
        parts.append(Part("ellipse", 0, 0, W * 0.25, W * 0.25, (30, 30, 30), h * 0.2))  # hole
        for x in rng.uniform(-0.4 * L, 0.4 * L, 5):
            grasps.append((x, 0.0, math.pi / 2, opening(rng, W, (1.1, 1.25), 60.0), 0.0))
    else:
        bar(0, 0, rng.uniform(320, 460), rng.uniform(30, 55), 0.0, 5)
    return ObjectModel(parts, grasps)


def scaled_model(model: ObjectModel, k: float) -> ObjectModel:
    """``model`` with every length (positions, sizes, openings, jaws) times ``k``."""
    parts = [
        replace(
            p,
            cx=p.cx * k,
            cy=p.cy * k,
            a=p.a * k,
            b=p.b * k,
            points=None if p.points is None else p.points * k,
        )
        for p in model.parts
    ]
    grasps = [(x * k, y * k, t, o * k, j * k) for x, y, t, o, j in model.grasps]
    return replace(model, parts=parts, grasps=grasps)


def render_jacquard_scene(
    object_index: int, scene: int, seed: int, size: int = JACQUARD_SIZE
) -> dict:
    """One scene at ``size`` px (N): ``rgb`` ``(N, N, 3)`` uint8; ``perfect`` and ``stereo`` depth
    ``(N, N)`` float32 metres (stereo -1 where matching failed); ``mask`` ``(N, N)`` bool;
    ``grasps`` ``(G, 5)`` Jacquard lines ``(x, y, theta, opening, jaw)`` in pixels of the render."""
    obj_rng = streams.stream(seed, streams.JACQUARD, object_index)
    view_rng = streams.stream(seed, streams.JACQUARD, object_index, scene + 1)
    k = size / JACQUARD_SIZE
    model = scaled_model(build_jacquard_object(obj_rng), k)
    bg, floor = jacquard_background(view_rng, size)
    pose = (
        size / 2 + view_rng.normal(0, 40) * k,
        size / 2 + view_rng.normal(0, 40) * k,
        view_rng.uniform(-math.pi, math.pi),
    )
    light_angle = view_rng.uniform(0, 2 * math.pi)
    light = np.array([math.cos(light_angle), math.sin(light_angle)], np.float32)
    rgb, perfect, mask = render_object(
        model, pose, bg, floor, light, shadow_offset=(_px(10, k), _px(14, k)), shadow_sigma=6 * k
    )
    # simulated stereo: smooth distortion, quantisation, and failed matches (-1) along edges
    stereo = perfect + smooth_noise(view_rng, perfect.shape, _px(128, k), STEREO_NOISE_M)
    stereo = np.round(stereo / STEREO_STEP_M) * STEREO_STEP_M
    edge = np.ones((max(2, _px(5, k)),) * 2, np.uint8)
    edges = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_GRADIENT, edge)
    holes = edges.astype(bool) & (smooth_noise(view_rng, perfect.shape, _px(16, k), 1.0) > 0.6)
    stereo = np.where(holes, -1.0, stereo).astype(np.float32)
    x, y, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    lines = []
    for gx, gy, theta, width, _ in model.grasps:
        wx, wy = x + c * gx - s * gy, y + s * gx + c * gy
        for jaw in width * np.array([0.5, 1.0, 1.5]):  # Jacquard lists several jaw sizes per grasp
            lines.append((wx, wy, float(wrap_angle(theta + phi)), width, jaw))
    return {
        "rgb": rgb,
        "perfect": perfect,
        "stereo": stereo,
        "mask": mask,
        "grasps": np.array(lines),
    }


def _write_jacquard_job(job) -> None:
    out_dir, i, k, seed, size = job
    scene = render_jacquard_scene(i, k, seed, size)
    write_jacquard_image(
        out_dir,
        f"synthetic{i:05d}",
        k,
        scene["rgb"],
        scene["perfect"],
        scene["stereo"],
        scene["mask"],
        scene["grasps"],
    )


def write_synthetic_jacquard(
    out_dir: str | Path,
    seed: int,
    objects: int,
    scenes_per_object: int,
    workers: int = 1,
    progress=None,
    size: int = JACQUARD_SIZE,
) -> int:
    """Write ``objects x scenes_per_object`` Jacquard-layout scenes of ``size`` px into ``out_dir``;
    returns the count."""
    jobs = [
        (Path(out_dir), i, k, seed, size) for i in range(objects) for k in range(scenes_per_object)
    ]
    parallel_map(_write_jacquard_job, jobs, workers, progress)
    return len(jobs)
