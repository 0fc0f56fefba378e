"""The Cornell rectangle metric (Jiang et al. 2011; used by GG-CNN and GR-ConvNet).

A predicted grasp rectangle is *correct* when, for at least one positive ground-truth rectangle,

* the grasp angles differ by **less than 30 degrees** (modulo 180 degrees), and
* the Jaccard index (IoU) of the two rectangles is **strictly above 0.25**.

IoU is exact: the intersection of two convex quadrilaterals is computed by Sutherland-Hodgman
polygon clipping and measured with the shoelace formula (no raster).

Rectangles are ``(4, 2)`` arrays of ``(x, y)`` corners in pixels, Cornell file order
(see :mod:`fogl.grasp.rectangles`). Both IoU and the angle test are invariant to the corner order
direction (clockwise or not) and to a common scaling of both rectangles.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .rectangles import angle_difference, rectangles_to_grasps

ANGLE_THRESHOLD_DEG = 30.0
IOU_THRESHOLD = 0.25
# Floating-point slack at the thresholds: a value within this distance of a threshold counts as
# *on* it, so it fails the strict inequality (an angle computed from corners as 29.9999999999
# degrees is treated as 30). These are numerical tolerances, not tunable parameters.
ANGLE_TOLERANCE_DEG = 1e-6
IOU_TOLERANCE = 1e-9


def _as_rectangle(a, name: str) -> np.ndarray:
    r = np.asarray(a, dtype=np.float64)
    if r.shape != (4, 2):
        raise ValueError(f"{name} must be a (4, 2) array of (x, y) corners, got shape {r.shape}")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"{name} has non-finite corners: {r.tolist()}")
    return r


def polygon_area(poly: np.ndarray) -> float:
    """Unsigned area of a simple polygon given as ``(K, 2)`` vertices (shoelace formula)."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _clip_convex(subject: np.ndarray, clipper: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: the part of convex ``subject`` inside convex ``clipper`` (positive
    orientation)."""
    output = [tuple(p) for p in subject]
    n = len(clipper)
    for i in range(n):
        if not output:
            break
        e0, e1 = clipper[i], clipper[(i + 1) % n]
        ex, ey = e1[0] - e0[0], e1[1] - e0[1]

        def side(p, e0=e0, ex=ex, ey=ey):
            return ex * (p[1] - e0[1]) - ey * (p[0] - e0[0])

        inputs, output = output, []
        prev = inputs[-1]
        prev_side = side(prev)
        for cur in inputs:
            cur_side = side(cur)
            if cur_side >= 0:
                if prev_side < 0:
                    t = prev_side / (prev_side - cur_side)
                    output.append(
                        (prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1]))
                    )
                output.append(cur)
            elif prev_side >= 0:
                t = prev_side / (prev_side - cur_side)
                output.append((prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])))
            prev, prev_side = cur, cur_side
    return np.array(output, dtype=np.float64).reshape(-1, 2)


def rectangle_iou(a, b) -> float:
    """Exact intersection over union of two grasp rectangles.

    Args:
        a, b: ``(4, 2)`` arrays of ``(x, y)`` corners in pixels (any consistent corner order; the
            quadrilaterals must be convex, as rectangles are).

    Returns:
        IoU in ``[0, 1]``; 0 when either rectangle has zero area.
    """
    a = _as_rectangle(a, "a")
    b = _as_rectangle(b, "b")
    area_a, area_b = polygon_area(a), polygon_area(b)
    if area_a <= 0.0 or area_b <= 0.0:
        return 0.0
    clipper = b if _signed_area(b) > 0 else b[::-1]
    inter = polygon_area(_clip_convex(a, clipper))
    union = area_a + area_b - inter
    return float(min(max(inter / union, 0.0), 1.0)) if union > 0 else 0.0


def grasp_correct(
    pred,
    gts: Sequence,
    angle_threshold_deg: float = ANGLE_THRESHOLD_DEG,
    iou_threshold: float = IOU_THRESHOLD,
) -> bool:
    """Cornell rectangle metric for one prediction.

    Args:
        pred: ``(4, 2)`` predicted rectangle corners ``(x, y)`` in pixels, Cornell order.
        gts: sequence of ``(4, 2)`` positive ground-truth rectangles (same frame and order).
        angle_threshold_deg: the angle difference must be strictly below this (degrees, mod 180).
        iou_threshold: the IoU must be strictly above this.

    Returns:
        True when some ground truth satisfies both conditions.
    """
    pred = _as_rectangle(pred, "pred")
    if len(gts) == 0:
        return False
    gts = np.stack([_as_rectangle(g, f"gts[{i}]") for i, g in enumerate(gts)])
    return bool(_correct_against(pred, gts, angle_threshold_deg, iou_threshold))


def _correct_against(
    pred: np.ndarray, gts: np.ndarray, angle_threshold_deg: float, iou_threshold: float
) -> bool:
    pred_grasp = rectangles_to_grasps(pred)
    gt_grasps = rectangles_to_grasps(gts)
    angle_ok = (
        np.degrees(angle_difference(pred_grasp[2], gt_grasps[:, 2]))
        < angle_threshold_deg - ANGLE_TOLERANCE_DEG
    )
    if not angle_ok.any():
        return False
    # Rectangles whose circumscribed circles do not meet cannot overlap: skip the exact clip.
    radius_pred = np.linalg.norm(pred - pred.mean(axis=0), axis=1).max()
    radius_gt = np.linalg.norm(gts - gts.mean(axis=1, keepdims=True), axis=2).max(axis=1)
    close = np.linalg.norm(gt_grasps[:, :2] - pred_grasp[:2], axis=1) < radius_pred + radius_gt
    for k in np.flatnonzero(angle_ok & close):
        if rectangle_iou(pred, gts[k]) > iou_threshold + IOU_TOLERANCE:
            return True
    return False


def grasp_accuracy(
    preds,
    gts_per_image: Sequence,
    angle_threshold_deg: float = ANGLE_THRESHOLD_DEG,
    iou_threshold: float = IOU_THRESHOLD,
) -> float:
    """Grasp accuracy in percent: share of images whose top-1 prediction is correct.

    Args:
        preds: ``(N, 4, 2)`` top-1 predicted rectangles, one per image (pixels).
        gts_per_image: N arrays of shape ``(K_i, 4, 2)`` positive rectangles (NaN-padded rows, as
            stored in prepared data, are ignored).

    Returns:
        Accuracy in percent (0-100). An empty batch raises ``ValueError``.
    """
    preds = np.asarray(preds, dtype=np.float64)
    if len(preds) == 0:
        raise ValueError("grasp_accuracy needs at least one image")
    if len(preds) != len(gts_per_image):
        raise ValueError(f"{len(preds)} predictions but {len(gts_per_image)} ground-truth sets")
    return 100.0 * float(
        np.mean(correct_flags(preds, gts_per_image, angle_threshold_deg, iou_threshold))
    )


def correct_flags(
    preds,
    gts_per_image: Sequence,
    angle_threshold_deg: float = ANGLE_THRESHOLD_DEG,
    iou_threshold: float = IOU_THRESHOLD,
) -> np.ndarray:
    """Per-image correctness (bool array of length N) for ``(N, 4, 2)`` top-1 predictions."""
    preds = np.asarray(preds, dtype=np.float64)
    flags = np.zeros(len(preds), dtype=bool)
    for i, (pred, gts) in enumerate(zip(preds, gts_per_image)):
        gts = np.asarray(gts, dtype=np.float64).reshape(-1, 4, 2)
        gts = gts[np.isfinite(gts).all(axis=(1, 2))]
        if len(gts) and np.isfinite(pred).all():
            flags[i] = _correct_against(pred, gts, angle_threshold_deg, iou_threshold)
    return flags
