"""Known-answer tests for the Cornell rectangle metric (hand-computed values)."""

import math

import numpy as np
import pytest

from fogl.grasp import grasp_accuracy, grasp_correct, grasps_to_rectangles, rectangle_iou
from fogl.grasp.metric import correct_flags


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
