"""The synthetic Cornell-layout set: planning its 885 images, rendering them, writing the folder;
and the held-out views of its object instances, a test set of their own.

Top-down RGB-D images of 640x480 on a white tabletop, ids 0100-0949 and 1000-1034 in folders
``01``-``10``, a ``z.txt`` object map, and ``cpos``/``cneg`` rectangle files. The object names
and their image counts are the real dataset's, so the shipped category map gives Table I's 22
categories and counts. Several images are views (new pose) of one object instance (new size and
colour), as in Cornell.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import DataError
from ...grasp import grasps_to_rectangles, rectangles_to_grasps
from ..categories import DEFAULT_MAP, OTHERS, load_category_map
from ..cornell import write_cornell_image
from . import streams
from .categories import build_instance
from .output import parallel_map
from .render import render_object, smooth_noise

CORNELL_WIDTH, CORNELL_HEIGHT = 640, 480
# Real Cornell image ids: 850 ids from 0100 and 35 from 1000.
CORNELL_IDS = tuple(range(100, 950)) + tuple(range(1000, 1035))


def cornell_background(rng) -> tuple[np.ndarray, np.ndarray]:
    """White tabletop with gentle vignetting, ``(H, W, 3)`` uint8, and its depth, ``(H, W)``
    float32: a slightly tilted plane (metres)."""
    h, w = CORNELL_HEIGHT, CORNELL_WIDTH
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    base = rng.uniform(212, 238)
    vignette = 1.0 - 0.08 * (((xs - w / 2) / w) ** 2 + ((ys - h / 2) / h) ** 2) * 4
    tone = base * vignette + smooth_noise(rng, (h, w), 80, 2.0)
    tint = np.array(
        [rng.uniform(0.98, 1.0), rng.uniform(0.98, 1.0), rng.uniform(0.96, 1.0)], np.float32
    )
    rgb = np.clip(tone[..., None] * tint, 0, 255).astype(np.uint8)
    d0 = rng.uniform(0.62, 0.7)
    depth = d0 + rng.uniform(-2e-5, 2e-5) * (xs - w / 2) + rng.uniform(4e-5, 8e-5) * (ys - h / 2)
    return rgb, depth.astype(np.float32)


def negatives(rng, positives: np.ndarray, n: int) -> np.ndarray:
    """``n`` negative rectangles ``(n, 4, 2)``: positives turned by a large angle or shifted off
    the object."""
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
    heldout: bool = False  # a held-out view: its pose and light come from their own stream


def plan_cornell(
    object_images: dict[str, int], category_of: dict[str, str], seed: int, views_per_object: int
) -> list[CornellImagePlan]:
    """Assign object instances and views to the Cornell image ids (like Cornell: views of one
    object are consecutive)."""
    n_images = sum(object_images.values())
    if n_images != len(CORNELL_IDS):
        raise DataError(
            f"the object list has {n_images} images; the Cornell layout has {len(CORNELL_IDS)} ids"
        )
    rng = streams.stream(seed, streams.CORNELL_LAYOUT)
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
    """Render one Cornell-layout image: ``rgb`` ``(480, 640, 3)`` uint8, ``depth`` ``(480, 640)``
    float32 metres, ``positives`` and ``negatives`` ``(N, 4, 2)`` rectangles (raw pixels)."""
    inst_rng = streams.stream(seed, streams.CORNELL_INSTANCE, plan.object_id)
    view_stream = streams.CORNELL_HELDOUT_VIEW if plan.heldout else streams.CORNELL_VIEW
    view_rng = streams.stream(seed, view_stream, plan.image_id)
    model = build_instance(plan.category, plan.object_name, inst_rng)
    bg, table = cornell_background(view_rng)
    pose = (
        CORNELL_WIDTH / 2 + view_rng.normal(0, 25),
        CORNELL_HEIGHT / 2 + view_rng.normal(0, 20),
        view_rng.uniform(-math.pi, math.pi),
    )
    light_angle = view_rng.uniform(0, 2 * math.pi)
    light = np.array([math.cos(light_angle), math.sin(light_angle)], np.float32)
    rgb, depth, _ = render_object(model, pose, bg, table, light)
    # grasps from the object's frame into the image: (N, 5) cx, cy, theta, opening, jaw
    local = np.array(model.grasps, dtype=np.float64)
    x, y, phi = pose
    c, s = math.cos(phi), math.sin(phi)
    world = local.copy()
    world[:, 0] = x + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = y + s * local[:, 0] + c * local[:, 1]
    world[:, 2] = local[:, 2] + phi
    positives = grasps_to_rectangles(world)
    neg = negatives(view_rng, positives, int(view_rng.integers(2, 5)))
    return {"rgb": rgb, "depth": depth, "positives": positives, "negatives": neg}


def _write_cornell_job(job) -> None:
    out_dir, plan, seed = job
    img = render_cornell_image(plan, seed)
    write_cornell_image(
        out_dir, plan.image_id, img["rgb"], img["depth"], img["positives"], img["negatives"]
    )


def write_cornell_plans(
    out_dir: str | Path, plans: list[CornellImagePlan], seed: int, workers: int = 1, progress=None
) -> None:
    """Render and write the given images, and the ``z.txt`` object map listing them."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    parallel_map(_write_cornell_job, [(out_dir, plan, seed) for plan in plans], workers, progress)
    # background ids only keep the z.txt format; no background images are written
    lines = [f"{p.image_id} {p.object_id} {p.object_name} {p.object_id % 10}" for p in plans]
    (out_dir / "z.txt").write_text("\n".join(lines) + "\n")


def default_cornell_plan(seed: int, views_per_object: int) -> list[CornellImagePlan]:
    """The plan of the full 885-image synthetic Cornell set (real object names and counts)."""
    with DEFAULT_MAP.open(newline="") as f:
        object_images = {r["object_name"]: int(r["cornell_images"]) for r in csv.DictReader(f)}
    mapping = load_category_map(DEFAULT_MAP)
    category_of = {n: mapping[n].category for n in object_images}
    return plan_cornell(object_images, category_of, seed, views_per_object)


def plan_heldout(plans: list[CornellImagePlan], views_per_object: int) -> list[CornellImagePlan]:
    """``views_per_object`` new views of every robot-category object instance of ``plans`` (the
    same instance: size, shape and colour; a new pose and light), ids from 0100 in instance order.
    They form a test set of the image-wise kind: the instances are the training set's, the views
    are not. The ``others`` (the server's set, never in the test split) get none."""
    instances = {p.object_id: p for p in plans if p.category not in OTHERS}
    ids = iter(range(100, 100 + views_per_object * len(instances)))
    return [
        CornellImagePlan(next(ids), i, p.object_name, p.category, view, heldout=True)
        for i, p in sorted(instances.items())
        for view in range(views_per_object)
    ]


def write_synthetic_cornell(
    out_dir: str | Path, seed: int, views_per_object: int, workers: int = 1, progress=None
) -> list[CornellImagePlan]:
    """Write the synthetic Cornell-layout dataset (885 images + ``z.txt``) into ``out_dir``."""
    plans = default_cornell_plan(seed, views_per_object)
    write_cornell_plans(out_dir, plans, seed, workers, progress)
    return plans


def write_synthetic_heldout(
    out_dir: str | Path,
    seed: int,
    views_per_object: int,
    heldout_views: int,
    workers: int = 1,
    progress=None,
) -> list[CornellImagePlan]:
    """Write the held-out views of the synthetic Cornell set (``heldout_views`` per object
    instance, a Cornell-layout folder of its own) into ``out_dir``."""
    plans = plan_heldout(default_cornell_plan(seed, views_per_object), heldout_views)
    write_cornell_plans(out_dir, plans, seed, workers, progress)
    return plans
