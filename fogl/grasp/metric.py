"""The Cornell rectangle metric (Jiang et al. 2011; used by GG-CNN and GR-ConvNet).

A predicted grasp rectangle is *correct* when, for at least one positive ground-truth rectangle,

* the grasp angles differ by **less than 30 degrees** (modulo 180 degrees), and
* the Jaccard index (IoU) of the two rectangles is **strictly above 0.25**.

IoU is exact: the intersection of two convex quadrilaterals is computed by Sutherland-Hodgman
polygon clipping and measured with the shoelace formula (no raster).

Rectangles are ``(4, 2)`` arrays of ``(x, y)`` corners in pixels, Cornell file order
(see :mod:`fogl.grasp.rectangles`). Both IoU and the angle test are invariant to the corner order
direction (clockwise or not) and to a common scaling of both rectangles.

:func:`correct_flags` scores a whole batch with array operations and gives the same booleans as
scoring each image on its own (:func:`grasp_correct`): the batch repeats the per-image
arithmetic operation for operation, and a pair whose angle or IoU lies too close to a threshold
for a different rounding to be ruled out is scored by the per-image code itself.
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
# Guard band of the batch angle test: on some builds the batch conversion to grasps may round
# ``theta`` otherwise than the per-image one (vectorised arctan2 loops can differ by a few ulp,
# under 1e-12 degrees), so a pair whose angle difference is this close to the limit is scored per
# image.
BATCH_ANGLE_GUARD_DEG = 1e-9
# Unit roundoff of float64: the relative error of one rounded operation.
_UNIT_ROUNDOFF = np.finfo(np.float64).eps / 2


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
    """The metric for one finite ``(4, 2)`` prediction against ``(K, 4, 2)`` finite ground truths,
    one ground truth after another: the reference that :func:`correct_flags` reproduces."""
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
    """Per-image correctness (bool array of length N) for ``(N, 4, 2)`` top-1 predictions.

    ``gts_per_image`` holds N arrays of ``(K_i, 4, 2)`` positive rectangles, or one ``(N, G, 4, 2)``
    array; rows with a non-finite corner are ignored, and an image without a finite prediction or
    without a ground truth is not correct. The result equals :func:`_correct_flags_per_image`
    (:func:`grasp_correct` image by image) flag for flag.
    """
    preds = np.asarray(preds, dtype=np.float64)
    flags = np.zeros(len(preds), dtype=bool)
    n = min(len(preds), len(gts_per_image))
    if n == 0:
        return flags
    if preds.shape[1:] != (4, 2):
        raise ValueError(f"preds must have shape (N, 4, 2), got {preds.shape}")
    gts, image = _stacked_ground_truths(gts_per_image, n)  # (M, 4, 2), (M,)
    finite = np.isfinite(preds[:n]).all(axis=(1, 2))  # (n,)
    keep = finite[image]
    gts, image = gts[keep], image[keep]
    if len(gts) == 0:
        return flags
    # Grasps and circumscribed radii of the finite predictions, looked up per pair.
    pred_grasps = np.full((n, 5), np.nan)
    radius_pred = np.full(n, np.nan)
    scored = preds[:n][finite]  # (F, 4, 2)
    pred_grasps[finite] = rectangles_to_grasps(scored)
    radius_pred[finite] = _circumradius(scored)
    gt_grasps = rectangles_to_grasps(gts)  # (M, 5)
    pred_grasp = pred_grasps[image]  # (M, 5): each pair's prediction
    angle = np.degrees(angle_difference(pred_grasp[:, 2], gt_grasps[:, 2]))  # (M,)
    angle_limit = angle_threshold_deg - ANGLE_TOLERANCE_DEG
    # The circumscribed-circle test of _correct_against, pair by pair. It needs no guard band: a
    # pair it could decide otherwise has circles that at most touch, hence no IoU above the limit.
    radius_gt = _circumradius(gts)  # (M,)
    distance = np.linalg.norm(gt_grasps[:, :2] - pred_grasp[:, :2], axis=1)
    close = distance < radius_pred[image] + radius_gt
    # Images with a pair near the angle limit are scored per image, exactly as grasp_correct does.
    per_image = np.zeros(len(preds), dtype=bool)
    per_image[image[close & (np.abs(angle - angle_limit) <= BATCH_ANGLE_GUARD_DEG)]] = True
    for i in np.flatnonzero(per_image):
        flags[i] = _correct_against(preds[i], gts[image == i], angle_threshold_deg, iou_threshold)
    candidate = np.flatnonzero((angle < angle_limit) & close & ~per_image[image])  # (P,)
    passed, undecided = _iou_above_batch(
        preds[image[candidate]], gts[candidate], iou_threshold + IOU_TOLERANCE
    )
    flags[image[candidate[passed]]] = True
    # The rest, in image order, by the exact scalar clip; an image stops at its first pass.
    for k in candidate[undecided]:
        i = image[k]
        if not flags[i] and rectangle_iou(preds[i], gts[k]) > iou_threshold + IOU_TOLERANCE:
            flags[i] = True
    return flags


def _correct_flags_per_image(
    preds,
    gts_per_image: Sequence,
    angle_threshold_deg: float = ANGLE_THRESHOLD_DEG,
    iou_threshold: float = IOU_THRESHOLD,
) -> np.ndarray:
    """:func:`correct_flags` one image at a time (:func:`_correct_against` per image): the
    reference the batch path reproduces."""
    preds = np.asarray(preds, dtype=np.float64)
    flags = np.zeros(len(preds), dtype=bool)
    for i, (pred, gts) in enumerate(zip(preds, gts_per_image)):
        gts = np.asarray(gts, dtype=np.float64).reshape(-1, 4, 2)
        gts = gts[np.isfinite(gts).all(axis=(1, 2))]
        if len(gts) and np.isfinite(pred).all():
            flags[i] = _correct_against(pred, gts, angle_threshold_deg, iou_threshold)
    return flags


def _stacked_ground_truths(gts_per_image, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The finite ground-truth rectangles of the first ``n`` images, stacked: ``(M, 4, 2)`` float64
    corners and the ``(M,)`` image of each, in image order and stored order within an image."""
    if isinstance(gts_per_image, np.ndarray) and gts_per_image.dtype != object:
        rows = np.asarray(gts_per_image[:n], dtype=np.float64).reshape(n, -1, 4, 2)
        valid = np.isfinite(rows).all(axis=(2, 3))  # (n, G)
        image = np.broadcast_to(np.arange(n)[:, None], valid.shape)[valid]
        return rows[valid], image
    gts, image = [], []
    for i, g in zip(range(n), gts_per_image):
        g = np.asarray(g, dtype=np.float64).reshape(-1, 4, 2)
        g = g[np.isfinite(g).all(axis=(1, 2))]
        gts.append(g)
        image.append(np.full(len(g), i, dtype=np.intp))
    return np.concatenate(gts), np.concatenate(image)


def _circumradius(rectangles: np.ndarray) -> np.ndarray:
    """Largest distance of a corner from the corner mean: ``(..., 4, 2)`` -> ``(...)`` pixels (the
    radius of the circles in the circle test of :func:`_correct_against`, computed alike)."""
    centre = rectangles.mean(axis=-2, keepdims=True)
    return np.linalg.norm(rectangles - centre, axis=-1).max(axis=-1)


def _shoelace_batch(x: np.ndarray, y: np.ndarray, count: np.ndarray) -> tuple[np.ndarray, ...]:
    """Twice the signed areas of P polygons, and how far any other summation order can put them.

    Args:
        x, y: ``(P, V)`` vertex coordinates, of which the first ``count[p]`` are polygon ``p``'s.
        count: ``(P,)`` vertex counts (at least 1).

    Returns:
        ``(P,)`` shoelace sums ``sum x_i y_(i+1) - sum y_i x_(i+1)`` and ``(P,)`` bounds on the
        difference between two evaluations of them in any order (twice the error bound
        ``gamma_(K+1) * sum |terms|`` of a K-term dot product, with a factor 2 to spare).
    """
    j = np.arange(x.shape[1])
    closing = j == (count - 1)[:, None]  # (P, V): the last vertex, followed by the first
    x_next = np.where(closing, x[:, :1], np.roll(x, -1, axis=1))
    y_next = np.where(closing, y[:, :1], np.roll(y, -1, axis=1))
    used = j < count[:, None]
    forward = np.where(used, x * y_next, 0.0)
    backward = np.where(used, y * x_next, 0.0)
    magnitude = np.abs(forward).sum(axis=1) + np.abs(backward).sum(axis=1)
    return forward.sum(axis=1) - backward.sum(axis=1), 4 * (count + 2) * _UNIT_ROUNDOFF * magnitude


def _clip_convex_batch(subject: np.ndarray, clipper: np.ndarray) -> tuple[np.ndarray, ...]:
    """:func:`_clip_convex` on P pairs at once, with the same operations in the same order, so the
    vertices come out bit for bit the same.

    Args:
        subject: ``(P, 4, 2)`` polygons to clip.
        clipper: ``(P, 4, 2)`` convex clippers, positive orientation.

    Returns:
        ``(P, V)`` x and y vertex coordinates and ``(P,)`` counts: pair ``p``'s clipped polygon is
        its first ``count[p]`` vertices, in :func:`_clip_convex`'s order.
    """
    x, y = subject[..., 0], subject[..., 1]
    count = np.full(len(subject), subject.shape[1])
    rows = np.arange(len(subject))
    n = clipper.shape[1]
    for i in range(n):
        e0x, e0y = clipper[:, i, 0, None], clipper[:, i, 1, None]  # (P, 1)
        ex = clipper[:, (i + 1) % n, 0, None] - e0x
        ey = clipper[:, (i + 1) % n, 1, None] - e0y
        side = ex * (y - e0y) - ey * (x - e0x)  # (P, V)
        # The previous vertex of vertex j: j - 1, and the last one for the first.
        last = np.maximum(count - 1, 0)
        x_prev = np.concatenate([x[rows, last, None], x[:, :-1]], axis=1)
        y_prev = np.concatenate([y[rows, last, None], y[:, :-1]], axis=1)
        side_prev = np.concatenate([side[rows, last, None], side[:, :-1]], axis=1)
        used = np.arange(x.shape[1]) < count[:, None]
        inside = side >= 0
        with np.errstate(divide="ignore", invalid="ignore"):  # only crossing edges are kept
            t = side_prev / (side_prev - side)
            x_cross = x_prev + t * (x - x_prev)
            y_cross = y_prev + t * (y - y_prev)
        # Each input vertex emits the crossing into or out of the half-plane (if any), then
        # itself if inside; the kept ones, in row-major order, are the clipped polygon.
        keep = np.stack([used & (inside != (side_prev >= 0)), used & inside], axis=2)  # (P, V, 2)
        keep = keep.reshape(len(x), -1)  # (P, 2V)
        count = keep.sum(axis=1)
        slot = np.cumsum(keep, axis=1)[keep] - 1
        row = np.nonzero(keep)[0]
        width = max(int(count.max()), 1)
        x_out, y_out = np.zeros((len(x), width)), np.zeros((len(x), width))
        x_out[row, slot] = np.stack([x_cross, x], axis=2).reshape(len(x), -1)[keep]
        y_out[row, slot] = np.stack([y_cross, y], axis=2).reshape(len(x), -1)[keep]
        x, y = x_out, y_out
    return x, y, count


def _iou_above_batch(a: np.ndarray, b: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """Whether ``rectangle_iou(a[p], b[p]) > limit`` for P pairs of ``(4, 2)`` rectangles.

    The clip repeats the scalar one exactly; only the shoelace sums may be added in another order
    than NumPy's dot products, and their error bounds decide whether that could move the IoU
    across ``limit``.

    Args:
        a, b: ``(P, 4, 2)`` finite rectangles (pixels).
        limit: the IoU must be strictly above this.

    Returns:
        ``(P,)`` booleans ``passed`` (decided, IoU above ``limit``) and ``undecided`` (a degenerate
        rectangle or an IoU within rounding of ``limit``: to be scored by :func:`rectangle_iou`).
    """
    if len(a) == 0:
        return np.zeros(0, dtype=bool), np.zeros(0, dtype=bool)
    four = np.full(len(a), 4)
    signed_a, bound_a = _shoelace_batch(a[..., 0], a[..., 1], four)
    signed_b, bound_b = _shoelace_batch(b[..., 0], b[..., 1], four)
    clipper = np.where((signed_b > 0)[:, None, None], b, b[:, ::-1])
    x, y, count = _clip_convex_batch(a, clipper)
    signed_inter, bound_inter = _shoelace_batch(x, y, np.maximum(count, 1))
    polygon = count >= 3  # fewer vertices: no area, in both evaluations
    inter = np.where(polygon, 0.5 * np.abs(signed_inter), 0.0)
    error_inter = np.where(polygon, 0.5 * bound_inter, 0.0)
    area_a, area_b = 0.5 * np.abs(signed_a), 0.5 * np.abs(signed_b)
    union = area_a + area_b - inter
    error_union = 0.5 * (bound_a + bound_b) + error_inter
    with np.errstate(divide="ignore", invalid="ignore"):
        iou = inter / union
        # Bound on |IoU here - IoU of rectangle_iou| once the union is well away from zero: the
        # area errors through the quotient, plus a few roundings of the quotient itself.
        margin = (1 + iou) * (2 * (error_inter + error_union) / union + 16 * _UNIT_ROUNDOFF)
    decided = (
        (np.abs(signed_a) > bound_a)  # the rectangle_iou orientation and area > 0 tests agree
        & (np.abs(signed_b) > bound_b)
        & (error_union < 0.25 * union)
        & (iou <= 2.0)
        & (np.abs(iou - limit) > margin)
    )
    return decided & (iou > limit), ~decided
