"""Known-answer tests for the Cornell rectangle metric (hand-computed values), and the batch
metric against the per-image one on random batches."""

import math

import numpy as np
import pytest

from fogl.grasp import (
    grasp_accuracy,
    grasp_correct,
    grasps_to_rectangles,
    metric,
    rectangle_iou,
    rectangles_to_grasps,
)
from fogl.grasp.metric import _correct_flags_per_image, correct_flags


def box(x0, y0, x1, y1):
    """Axis-aligned rectangle in Cornell order: p0->p1 vertical plate edge, p1->p2 along +x."""
    return np.array([[x0, y0], [x0, y1], [x1, y1], [x1, y0]], dtype=float)


def grasp_rect(cx, cy, theta_deg, opening, jaw):
    return grasps_to_rectangles([cx, cy, math.radians(theta_deg), opening, jaw])


class TestIoU:
    def test_identical(self):
        assert rectangle_iou(box(0, 0, 4, 2), box(0, 0, 4, 2)) == pytest.approx(1.0)

    def test_half_overlap_unit_squares(self):
        # intersection 0.5, union 1.5
        assert rectangle_iou(box(0, 0, 1, 1), box(0.5, 0, 1.5, 1)) == pytest.approx(1 / 3)

    def test_square_and_its_45_degree_rotation(self):
        # Two side-2 squares, one turned 45 deg: intersection is a regular octagon of area
        # 8*sqrt(2) - 8, union 16 - 8*sqrt(2), so IoU = 1/sqrt(2).
        a = box(-1, -1, 1, 1)
        b = grasp_rect(0, 0, 45, 2, 2)
        assert rectangle_iou(a, b) == pytest.approx(1 / math.sqrt(2), abs=1e-12)

    def test_containment(self):
        assert rectangle_iou(box(0, 0, 10, 10), box(2, 2, 4, 7)) == pytest.approx(10 / 100)

    def test_disjoint_and_touching(self):
        assert rectangle_iou(box(0, 0, 1, 1), box(3, 3, 4, 4)) == 0.0
        assert rectangle_iou(box(0, 0, 1, 1), box(1, 0, 2, 1)) == pytest.approx(0.0, abs=1e-12)

    def test_corner_order_does_not_matter(self):
        a = grasp_rect(5, 5, 20, 8, 4)
        b = grasp_rect(6, 5.5, -10, 9, 5)
        ref = rectangle_iou(a, b)
        assert rectangle_iou(a[::-1], b) == pytest.approx(ref)
        assert rectangle_iou(a, np.roll(b, 1, axis=0)) == pytest.approx(ref)
        assert rectangle_iou(b, a) == pytest.approx(ref)

    def test_symmetric_shift_formula(self):
        # 4x1 boxes shifted by s along x: IoU = (4 - s) / (4 + s)
        for s in [0.0, 0.5, 1.0, 2.4, 3.9]:
            assert rectangle_iou(box(0, 0, 4, 1), box(s, 0, 4 + s, 1)) == pytest.approx(
                (4 - s) / (4 + s)
            )

    def test_degenerate_rectangle_has_zero_iou(self):
        flat = np.array([[0, 0], [0, 0], [1, 0], [1, 0]], dtype=float)
        assert rectangle_iou(flat, box(0, 0, 1, 1)) == 0.0

    def test_bad_shape_is_rejected(self):
        with pytest.raises(ValueError, match=r"\(4, 2\)"):
            rectangle_iou(np.zeros((3, 2)), box(0, 0, 1, 1))


class TestGraspCorrect:
    def test_iou_exactly_at_threshold_is_not_correct(self):
        gt = box(0, 0, 4, 1)
        # shift 2.4 gives IoU = 1.6 / 6.4 = 0.25 exactly: the inequality is strict
        assert rectangle_iou(box(2.4, 0, 6.4, 1), gt) == pytest.approx(0.25)
        assert not grasp_correct(box(2.4, 0, 6.4, 1), [gt])
        assert grasp_correct(box(2.3, 0, 6.3, 1), [gt])  # IoU 0.2698
        assert not grasp_correct(box(2.5, 0, 6.5, 1), [gt])  # IoU 0.2308

    @pytest.mark.parametrize(
        "theta_deg, expected",
        [
            (0, True),
            (29, True),
            (29.999, True),
            (30, False),
            (31, False),
            (-30, False),
            (-29.5, True),
        ],
    )
    def test_angle_threshold(self, theta_deg, expected):
        gt = grasp_rect(50, 50, 0, 40, 40)  # square, so IoU stays high under rotation
        pred = grasp_rect(50, 50, theta_deg, 40, 40)
        assert rectangle_iou(pred, gt) > 0.7
        assert grasp_correct(pred, [gt]) is expected

    @pytest.mark.parametrize(
        "pred_deg, gt_deg, expected",
        [
            (89, -89, True),
            (-89, 89, True),
            (80, -75, True),
            (80, -70, False),
            (75, -75, False),
            (90, -90, True),
            (10, 190, True),
            (0, 180, True),
        ],
    )
    def test_angle_wraps_around_plus_minus_90(self, pred_deg, gt_deg, expected):
        gt = grasp_rect(50, 50, gt_deg, 40, 40)
        pred = grasp_rect(50, 50, pred_deg, 40, 40)
        assert grasp_correct(pred, [gt]) is expected

    def test_any_ground_truth_suffices(self):
        far = grasp_rect(0, 0, 0, 10, 5)
        wrong_angle = grasp_rect(50, 50, 60, 20, 10)
        good = grasp_rect(51, 50, 10, 20, 10)
        pred = grasp_rect(50, 50, 0, 20, 10)
        assert not grasp_correct(pred, [far, wrong_angle])
        assert grasp_correct(pred, [far, wrong_angle, good])

    def test_no_ground_truth(self):
        assert not grasp_correct(box(0, 0, 1, 1), [])

    def test_half_turned_rectangle_is_the_same_grasp(self):
        gt = grasp_rect(20, 20, 35, 20, 8)
        assert grasp_correct(gt[[2, 3, 0, 1]], [gt])

    def test_accuracy_matches_plain_loop(self):
        rng = np.random.default_rng(3)
        preds, gts = [], []
        for _ in range(60):
            c = rng.uniform(10, 22, 2)
            gt = np.stack(
                [
                    grasps_to_rectangles(
                        [
                            *(c + rng.normal(0, 1, 2)),
                            rng.uniform(-np.pi / 2, np.pi / 2),
                            rng.uniform(4, 10),
                            3,
                        ]
                    )
                    for _ in range(rng.integers(1, 5))
                ]
            )
            gts.append(gt)
            preds.append(
                grasps_to_rectangles(
                    [
                        *(c + rng.normal(0, 1.5, 2)),
                        rng.uniform(-np.pi / 2, np.pi / 2),
                        rng.uniform(4, 10),
                        3,
                    ]
                )
            )
        loop = [grasp_correct(p, list(g)) for p, g in zip(preds, gts)]
        assert 0 < sum(loop) < len(loop)  # the case mix exercises both outcomes
        assert correct_flags(np.stack(preds), gts).tolist() == loop
        assert grasp_accuracy(np.stack(preds), gts) == pytest.approx(100 * np.mean(loop))

    def test_accuracy_ignores_nan_padding(self):
        gt = box(0, 0, 4, 2)
        padded = np.stack([gt, np.full((4, 2), np.nan)])
        assert grasp_accuracy(gt[None], [padded]) == 100.0


class TestBatchMatchesPerImage:
    """``correct_flags`` scores a batch with array operations; it must give the flags of
    ``_correct_against`` image by image (``_correct_flags_per_image``) on every input."""

    @staticmethod
    def random_batch(rng, n, rotated_exact=False):
        """``(n, 4, 2)`` predictions and their ground truths, as one ``(n, 8, 4, 2)`` NaN-padded
        float32 array (the stored layout) and as a list of float64 ``(K_i, 4, 2)`` arrays.

        Predictions are drawn near a ground truth, at an angle difference of 30 degrees give or
        take the tolerance, at an IoU of 0.25 give or take the tolerance, anywhere, as a copy of a
        ground truth, or non-finite; some images have no finite ground truth, some rows are
        partly NaN, some ground truths are degenerate.
        """
        g_max = 8
        stored = np.full((n, g_max, 4, 2), np.nan, dtype=np.float32)
        listed, preds = [], np.empty((n, 4, 2))
        limit = 30.0 - metric.ANGLE_TOLERANCE_DEG
        angle_edges = [30.0, limit, limit - 1e-10, limit + 1e-10, limit - 1e-8, limit + 1e-8]
        iou_limit = 0.25 + metric.IOU_TOLERANCE
        iou_edges = [0.25, iou_limit, iou_limit - 1e-13, iou_limit + 1e-13, iou_limit + 1e-10]
        for i in range(n):
            k = int(rng.integers(0, g_max + 1))
            centre = rng.uniform(10, 200, 2)
            grasps = np.column_stack(
                [
                    centre[0] + rng.normal(0, 5, k),
                    centre[1] + rng.normal(0, 5, k),
                    rng.uniform(-np.pi / 2, np.pi / 2, k),
                    rng.uniform(10, 60, k),
                    rng.uniform(5, 30, k),
                ]
            )
            if rng.random() < 0.5:  # annotated rectangles are not exact rectangles
                gts = grasps_to_rectangles(grasps) + rng.normal(0, 0.5, (k, 4, 2))
            else:  # axis-aligned boxes with integer corners, exact in float32
                x0, y0 = np.round(centre + rng.normal(0, 5, (k, 2))).T
                w, h = rng.integers(4, 40, (2, k))
                gts = np.array([box(*c) for c in zip(x0, y0, x0 + w, y0 + h)]).reshape(-1, 4, 2)
            if rotated_exact:  # float64 rectangles, exact up to rounding, at any angle
                gts = grasps_to_rectangles(grasps).reshape(-1, 4, 2)
            if k and rng.random() < 0.1:  # degenerate ground truth: all corners on one line
                gts[0] = np.linspace(gts[0, 0], gts[0, 2], 4)
            if k and rng.random() < 0.1:  # a partly NaN row is ignored
                gts[rng.integers(k), rng.integers(4), rng.integers(2)] = np.nan
            stored[i, :k] = gts
            listed.append(gts)
            case = rng.integers(7) if k else 3
            j = int(rng.integers(max(k, 1)))
            if case == 0:  # near a ground truth
                g = rectangles_to_grasps(gts[j]) + rng.normal(0, [3, 3, 0.3, 2, 1])
            elif case == 1:  # the angle difference right at the threshold, IoU well above
                g = rectangles_to_grasps(gts[j])
                g[2] += math.radians(rng.choice([-1, 1]) * rng.choice(angle_edges))
            elif case == 2:  # shifted along the opening so that IoU = (L - s) / (L + s) = q
                g = rectangles_to_grasps(gts[j])
                q = rng.choice(iou_edges)
                shift = g[3] * (1 - q) / (1 + q)
                pred = gts[j] + shift * np.array([math.cos(g[2]), math.sin(g[2])])
            elif case == 3:  # anywhere
                g = np.array([*rng.uniform(0, 220, 2), rng.uniform(-2, 2), *rng.uniform(4, 60, 2)])
            elif case == 4:  # a ground truth itself, half-turned
                pred = np.roll(gts[j], 2, axis=0)
            elif case == 5:  # a non-finite prediction
                g = np.array([np.nan, 50, 0, 10, 5]) if rng.random() < 0.5 else None
                pred = grasps_to_rectangles(g) if g is not None else np.full((4, 2), np.inf)
            else:  # a decoded-style prediction: jaw = half the opening
                g = rectangles_to_grasps(gts[j]) + rng.normal(0, [2, 2, 0.2, 3, 0])
                g[4] = 0.5 * g[3]
            if case in (0, 1, 3, 6):
                pred = grasps_to_rectangles(g)
            preds[i] = pred
        return preds, stored, listed

    @pytest.mark.parametrize("seed", range(12))
    def test_random_batches(self, seed):
        rng = np.random.default_rng(seed)
        preds, stored, listed = self.random_batch(rng, 120, rotated_exact=seed % 3 == 2)
        reference = _correct_flags_per_image(preds, listed)
        assert 0 < reference.sum() < len(reference)
        assert np.array_equal(correct_flags(preds, listed), reference)
        # The float32 layout holds other ground truths: compare each with its own reference.
        assert np.array_equal(correct_flags(preds, stored), _correct_flags_per_image(preds, stored))

    @pytest.mark.parametrize("seed", range(4))
    def test_other_thresholds(self, seed):
        rng = np.random.default_rng(100 + seed)
        preds, stored, _ = self.random_batch(rng, 80)
        angle, iou = rng.uniform(5, 60), rng.uniform(0.05, 0.8)
        assert np.array_equal(
            correct_flags(preds, stored, angle, iou),
            _correct_flags_per_image(preds, stored, angle, iou),
        )

    def test_edge_cases_take_the_per_image_paths(self, monkeypatch):
        """Near-threshold angles and IoUs are scored by the per-image code (the batch cannot
        rule out a different rounding there); check that the cases above reach both paths."""
        calls = {"_correct_against": 0, "rectangle_iou": 0}
        for name in calls:
            original = getattr(metric, name)

            def counted(*args, _name=name, _original=original):
                calls[_name] += 1
                return _original(*args)

            monkeypatch.setattr(metric, name, counted)
        rng = np.random.default_rng(7)
        preds, _, listed = self.random_batch(rng, 300, rotated_exact=True)
        metric.correct_flags(preds, listed)
        assert calls["_correct_against"] > 0
        assert calls["rectangle_iou"] > 0

    def test_stored_layout_and_empty_images(self):
        gt = box(0, 0, 4, 2)
        stored = np.full((4, 3, 4, 2), np.nan, dtype=np.float32)
        stored[0, 0] = gt
        stored[2, 1] = gt  # a padded row before the positive
        stored[3, 0] = gt
        preds = np.stack([gt, gt, gt, np.full((4, 2), np.nan)])
        assert correct_flags(preds, stored).tolist() == [True, False, True, False]
        assert correct_flags(preds, list(stored)).tolist() == [True, False, True, False]
        assert correct_flags(np.zeros((0, 4, 2)), []).tolist() == []

    def test_batch_clip_is_the_scalar_clip_bit_for_bit(self):
        rng = np.random.default_rng(11)
        p = 400
        shapes = np.column_stack(
            [
                rng.uniform(90, 110, (p, 2)),
                rng.uniform(-2, 2, p),
                rng.uniform(2, 60, (p, 2)),
            ]
        )
        a = grasps_to_rectangles(shapes)
        b = grasps_to_rectangles(np.roll(shapes, 1, axis=0)) + rng.normal(0, 1, (p, 4, 2))
        clipper = np.stack([q if metric._signed_area(q) > 0 else q[::-1] for q in b])
        x, y, count = metric._clip_convex_batch(a, clipper)
        for k in range(p):
            scalar = metric._clip_convex(a[k], clipper[k])
            batch = np.column_stack([x[k, : count[k]], y[k, : count[k]]])
            assert scalar.shape == batch.shape
            assert np.array_equal(scalar, batch)
        limit = 0.25 + metric.IOU_TOLERANCE
        passed, undecided = metric._iou_above_batch(a, b, limit)
        scalar = np.array([rectangle_iou(a[k], b[k]) > limit for k in range(p)])
        assert np.array_equal(passed[~undecided], scalar[~undecided])
        assert 0 < scalar.sum() < p

    def test_iou_within_rounding_of_the_limit_is_left_to_the_scalar_clip(self):
        gt = box(0, 0, 4, 1)
        limit = 0.25 + metric.IOU_TOLERANCE
        shift = 4 * (1 - limit) / (1 + limit)  # IoU = (4 - s) / (4 + s) = limit, up to rounding
        a = np.stack([box(shift, 0, 4 + shift, 1), box(2.3, 0, 6.3, 1), box(2.5, 0, 6.5, 1)])
        passed, undecided = metric._iou_above_batch(a, np.stack([gt] * 3), limit)
        assert undecided.tolist() == [True, False, False]
        assert passed.tolist() == [False, True, False]
