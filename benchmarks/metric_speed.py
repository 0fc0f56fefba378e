"""Speed of the batch Cornell metric against scoring image by image, written to
reports/metric_speed.md (with the machine and the command). Run from the repository root:

    python benchmarks/metric_speed.py
    python benchmarks/metric_speed.py --rectangles other/data/prepared/sweep/cornell/rectangles.npy

The ground truths are rows of a prepared dataset's ``rectangles.npy`` (``(N, G, 4, 2)`` float32,
NaN-padded; default data/prepared/sweep/cornell, after `dvc repro`), drawn with replacement to the
batch size; without one, Cornell-like rectangles are drawn at the working resolution. Each top-1
prediction is a decoded-style rectangle (jaw = half the opening): most near one of the image's
positives, the rest anywhere in the image, so that both outcomes and every stage of the metric
occur. Both functions score the same batch, and their flags must agree.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from fogl.config import Params, PrepareConfig
from fogl.grasp import grasps_to_rectangles, rectangles_to_grasps
from fogl.grasp.metric import _correct_flags_per_image, correct_flags
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]

OUT = ROOT / "reports" / "metric_speed.md"
PREPARED = ROOT / "data" / "prepared" / "sweep" / "cornell" / "rectangles.npy"
# the tables' working size
SIZE_PX = PrepareConfig.from_params(Params.load(ROOT / "params.yaml"), "sweep").size_px
BATCH_SIZES = (200, 1400)
NEAR_SHARE = 0.6  # predictions drawn around a positive; the rest anywhere in the image


def synthetic_rectangles(rng: np.random.Generator, n: int = 900, g: int = 8) -> np.ndarray:
    """``(n, g, 4, 2)`` float32 NaN-padded positives, 3-8 per image around one object."""
    out = np.full((n, g, 4, 2), np.nan, dtype=np.float32)
    for i in range(n):
        k = int(rng.integers(3, g + 1))
        centre = rng.uniform(0.3, 0.7, 2) * SIZE_PX
        opening = rng.uniform(0.2, 0.5) * SIZE_PX
        grasps = np.column_stack(
            [
                centre[0] + rng.normal(0, 0.05 * SIZE_PX, k),
                centre[1] + rng.normal(0, 0.05 * SIZE_PX, k),
                rng.uniform(-np.pi / 2, np.pi / 2) + rng.normal(0, 0.4, k),
                opening * rng.uniform(0.8, 1.2, k),
                0.5 * opening * rng.uniform(0.7, 1.3, k),
            ]
        )
        out[i, :k] = grasps_to_rectangles(grasps) + rng.normal(0, 0.2, (k, 4, 2))
    return out


def draw_batch(
    rng: np.random.Generator, rectangles: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 4, 2)`` predictions and the ``(n, G, 4, 2)`` ground truths of n drawn images."""
    gts = rectangles[rng.integers(len(rectangles), size=n)]
    preds = np.empty((n, 4, 2))
    for i, rows in enumerate(gts):
        positives = rectangles_to_grasps(rows[np.isfinite(rows).all(axis=(1, 2))])
        if rng.random() < NEAR_SHARE:
            g = positives[rng.integers(len(positives))].copy()
            g[:2] += rng.normal(0, 0.05 * SIZE_PX, 2)
            g[2] += rng.normal(0, np.radians(20))
            g[3] *= rng.uniform(0.7, 1.4)
        else:
            g = np.array(
                [
                    *rng.uniform(0, SIZE_PX, 2),
                    rng.uniform(-np.pi / 2, np.pi / 2),
                    rng.uniform(0.1, 0.6) * SIZE_PX,
                    0.0,
                ]
            )
        g[4] = 0.5 * g[3]
        preds[i] = grasps_to_rectangles(g)
    return preds, gts


def best_time(repeats: int, fn, *args) -> float:
    """Fastest of ``repeats`` calls ``fn(*args)``, in seconds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rectangles", type=Path, default=PREPARED)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.rectangles.is_file():
        rectangles = np.load(args.rectangles)
        path = args.rectangles.resolve()
        shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        source = f"rows of `{shown}` ({len(rectangles)} images)"
    else:
        rectangles = synthetic_rectangles(rng)
        source = f"synthetic Cornell-like rectangles ({len(rectangles)} images, {SIZE_PX} px)"
    rows = []
    for n in BATCH_SIZES:
        preds, gts = draw_batch(rng, rectangles, n)
        reference = _correct_flags_per_image(preds, gts)
        batch = correct_flags(preds, gts)
        if not np.array_equal(reference, batch):
            raise SystemExit(f"flags differ on the batch of {n}")
        t_ref = best_time(3, _correct_flags_per_image, preds, gts)
        t_new = best_time(20, correct_flags, preds, gts)
        pairs = int(np.isfinite(gts).all(axis=(2, 3)).sum())
        rows.append((n, pairs, 100 * reference.mean(), t_ref, t_new))
        print(f"metric_speed: {n} images {t_ref * 1e3:.1f} ms -> {t_new * 1e3:.2f} ms", flush=True)
    command = " ".join(["python", "benchmarks/metric_speed.py", *sys.argv[1:]])
    lines = [
        "# Speed of the Cornell rectangle metric",
        "",
        f"Machine: {machine()}. Command: `{command}`.",
        "",
        f"Ground truths: {source}, drawn with replacement. Predictions: {NEAR_SHARE:.0%} around "
        "one of the image's positives (centre +-5% of the image, angle +-20 deg, opening "
        "x0.7-1.4), the rest anywhere; jaw = half the opening, as decoded.",
        "Times are the fastest of 3 calls (image by image) and of 20 calls (batch); both gave the "
        "same flags on every image.",
        "",
        "| images | positive rectangles | accuracy (%) | image by image (ms) | batch (ms) "
        "| speed-up |",
        "|---|---|---|---|---|---|",
    ]
    for n, pairs, acc, t_ref, t_new in rows:
        lines.append(
            f"| {n} | {pairs} | {acc:.1f} | {t_ref * 1e3:.1f} | {t_new * 1e3:.2f} "
            f"| {t_ref / t_new:.0f}x |"
        )
    lines += [
        "",
        "Image by image is `_correct_flags_per_image` (`_correct_against` on each image: its "
        "grasp conversion, angle and circle tests, then `rectangle_iou` on its candidates until "
        "one passes); batch is `correct_flags` (the same tests as arrays over all (image, ground "
        "truth) pairs, the same Sutherland-Hodgman clip on all candidates at once, and the scalar "
        "code only where a value lies within rounding of a threshold).",
        "",
    ]
    OUT.write_text("\n".join(lines) + "\n")
    print(f"metric_speed: report {OUT}")


if __name__ == "__main__":
    main()
