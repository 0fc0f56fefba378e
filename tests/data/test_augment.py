import math

import numpy as np
import torch

from fogl.data.augment import (
    AugmentConfig,
    augment_batch,
    network_input,
    random_affines,
    warp_images,
)
from fogl.grasp import (
    grasps_to_rectangles,
    rectangles_to_grasps,
    rotation_matrix,
    translation_matrix,
)

S = 32
CFG = AugmentConfig(rotation_deg=180, zoom_min=0.9, zoom_max=1.2, shift_px=3)


def blob(x, y, size=S):
    img = torch.zeros(1, 1, size, size)
    img[0, 0, y - 1 : y + 2, x - 1 : x + 2] = 1.0
    return img


def centroid(img):
    w = img[0, 0].clamp(min=0)
    ys, xs = torch.meshgrid(
        torch.arange(img.shape[-2]).float(), torch.arange(img.shape[-1]).float(), indexing="ij"
    )
    return float((w * xs).sum() / w.sum()), float((w * ys).sum() / w.sum())


def test_identity_warp_is_exact():
    x = torch.rand(2, 4, S, S)
    eye = np.tile(np.array([[1.0, 0, 0], [0, 1.0, 0]]), (2, 1, 1))
    assert torch.allclose(warp_images(x, eye), x, atol=1e-6)


def test_translation_moves_content_by_whole_pixels():
    x = blob(10, 12)
    moved = warp_images(x, translation_matrix(3, -2)[None])
    assert torch.allclose(moved[0, 0, 10, 13], torch.tensor(1.0))
    assert centroid(moved) == (13.0, 10.0)


def test_image_and_rectangles_move_together():
    m = rotation_matrix(math.radians(90), ((S - 1) / 2, (S - 1) / 2))
    moved = warp_images(blob(20, 8), m[None])
    cx, cy = centroid(moved)
    expected = m[:, :2] @ np.array([20.0, 8.0]) + m[:, 2]
    assert abs(cx - expected[0]) < 0.05 and abs(cy - expected[1]) < 0.05


def test_augment_batch_is_seeded_and_consistent():
    inputs = torch.cat([blob(16, 16), blob(12, 18), blob(20, 14), blob(16, 11)], dim=1).repeat(
        3, 1, 1, 1
    )
    rect = grasps_to_rectangles([16, 16, 0.3, 8, 4])
    rects = np.tile(rect, (3, 2, 1, 1)).astype(np.float32)
    rects[:, 1] = np.nan
    a = augment_batch(inputs, rects, CFG, np.random.default_rng(5))
    b = augment_batch(inputs, rects, CFG, np.random.default_rng(5))
    assert torch.equal(a[0], b[0]) and np.array_equal(a[1], b[1], equal_nan=True)
    assert np.isnan(a[1][:, 1]).all()
    # the blob that sat on the grasp centre sits on the moved grasp centre
    for i in range(3):
        cx, cy = centroid(a[0][i : i + 1, :1])
        g = rectangles_to_grasps(a[1][i, 0])
        assert abs(cx - g[0]) < 0.3 and abs(cy - g[1]) < 0.3


def test_random_affines_stay_in_range():
    m = random_affines(200, S, CFG, np.random.default_rng(1))
    scales = np.sqrt(np.abs(np.linalg.det(m[:, :, :2])))
    assert scales.min() >= 0.9 - 1e-9 and scales.max() <= 1.2 + 1e-9
    centre = np.array([(S - 1) / 2] * 2)
    moved = np.einsum("nij,j->ni", m[:, :, :2], centre) + m[:, :, 2]
    assert np.abs(moved - centre).max() <= 3 + 1e-9


def test_network_input_layout():
    rgb = np.full((2, 3, S, S), 255, np.uint8)
    rgb[1, :, :, : S // 2] = 0
    depth = np.random.default_rng(0).normal(size=(2, 1, S, S)).astype(np.float32)
    x = network_input(rgb, depth)
    assert x.shape == (2, 4, S, S) and x.dtype == torch.float32
    assert torch.equal(x[:, 0:1], torch.from_numpy(depth))
    assert torch.allclose(x[0, 1:], torch.zeros(3, S, S))
    assert torch.allclose(x[1, 1:].mean(), torch.tensor(0.0), atol=1e-6)
