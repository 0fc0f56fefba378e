import math

import numpy as np
import pytest
import torch

from fogl.data.views import N_VIEWS, view_images, view_matrix, view_rectangles
from fogl.federated.data import GraspData
from fogl.grasp import grasp_correct, grasps_to_rectangles, rectangles_to_grasps

S = 7


def one_hot(x, y):
    img = torch.zeros(1, 1, S, S)
    img[0, 0, y, x] = 1.0
    return img


def test_views_by_hand():
    # the pixel at column 1, row 0 (top edge, left of centre), derived per view on paper
    expected = {
        0: (1, 0),  # unchanged
        1: (5, 6),  # half turn: (6 - x, 6 - y)
        2: (6, 1),  # clockwise quarter: (6 - y, x)
        3: (0, 5),  # anticlockwise quarter: (y, 6 - x)
        4: (5, 0),  # mirror: (6 - x, y)
        5: (1, 6),  # half turn, mirrored
        6: (0, 1),  # quarter, mirrored
        7: (6, 5),  # three quarters, mirrored
    }
    for view, (x, y) in expected.items():
        img = view_images(one_hot(1, 0), view)
        assert img[0, 0, y, x] == 1 and img.sum() == 1, view
        assert np.allclose(view_matrix(view, S) @ [1, 0, 1], [x, y]), view


@pytest.mark.parametrize("view", range(N_VIEWS))
def test_every_pixel_moves_where_its_matrix_says(view):
    m = view_matrix(view, S)
    img = torch.arange(S * S, dtype=torch.float32).view(1, 1, S, S)
    out = view_images(img, view)
    for y in range(S):
        for x in range(S):
            nx, ny = np.rint(m @ [x, y, 1]).astype(int)
            assert out[0, 0, ny, nx] == img[0, 0, y, x]


def test_the_eight_views_are_distinct_symmetries():
    img = torch.rand(1, 3, S, S)
    views = [view_images(img, v) for v in range(N_VIEWS)]
    for a in range(N_VIEWS):
        for b in range(a):
            assert not torch.equal(views[a], views[b])
        assert abs(abs(np.linalg.det(view_matrix(a, S)[:, :2])) - 1) < 1e-12


@pytest.mark.parametrize("view", range(N_VIEWS))
def test_a_grasp_stays_correct_on_its_own_view(view):
    size = 32
    gt = grasps_to_rectangles(np.array([[10.0, 20.0, math.radians(25), 9.0, 4.0]]))
    pred = grasps_to_rectangles(np.array([11.0, 19.5, math.radians(35), 8.0, 4.0]))
    assert grasp_correct(pred, gt)
    moved_gt = view_rectangles(gt, view, size)
    moved_pred = view_rectangles(pred, view, size)
    assert grasp_correct(moved_pred, moved_gt)
    # width and opening are kept; the centre moves with the pixels
    g = rectangles_to_grasps(moved_gt[0])
    assert np.allclose(g[3:], [9.0, 4.0])
    assert np.allclose(g[:2], view_matrix(view, size) @ [10.0, 20.0, 1.0])


def test_grasp_data_views_are_view_major_and_keep_padding():
    rng = np.random.default_rng(0)
    rects = np.full((3, 2, 4, 2), np.nan, np.float32)
    rects[:, 0] = grasps_to_rectangles(np.array([[10, 12, 0.3, 8, 4]] * 3))
    data = GraspData(torch.from_numpy(rng.random((3, 4, 32, 32), np.float32)), rects, np.arange(3))
    four = data.views(4)
    assert len(four) == 12 and four.rows.tolist() == [0, 1, 2] * 4
    assert torch.equal(four.inputs[6:9], view_images(data.inputs, 2))
    assert np.array_equal(four.rectangles[:3], rects, equal_nan=True)
    assert np.isnan(four.rectangles[:, 1]).all() and not np.isnan(four.rectangles[:, 0]).any()
    assert data.views(1) is data
    with pytest.raises(ValueError, match="1..8"):
        data.views(9)
