import math

import numpy as np
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from fogl.grasp import decode_grasp_maps, encode_grasp_maps, grasp_correct, grasps_to_rectangles

SIZE = 32


def encode(grasps, size=SIZE):
    g = torch.tensor(np.asarray(grasps, dtype=np.float32))[None]
    return encode_grasp_maps(
        g, torch.ones(g.shape[:2], dtype=torch.bool), size, size, width_scale=size
    )


def test_centre_third_known_pixels():
    maps = encode([[10, 12, 0.0, 12, 6]])
    q = maps[0, 0]
    # |dx| <= 12/6 = 2 and |dy| <= 6/2 = 3: a 5 x 7 block of pixels
    assert q.sum().item() == 35
    assert q[12 - 3 : 12 + 4, 10 - 2 : 10 + 3].all()
    assert torch.allclose(maps[0, 1][q > 0], torch.tensor(1.0))
    assert torch.allclose(maps[0, 2][q > 0], torch.tensor(0.0), atol=1e-6)
    assert torch.allclose(maps[0, 3][q > 0], torch.tensor(12 / SIZE))
    assert (maps[0, 1:][:, q == 0] == 0).all()


def test_angle_channels():
    maps = encode([[16, 16, math.pi / 4, 12, 6]])
    q = maps[0, 0] > 0
    assert torch.allclose(maps[0, 1][q], torch.tensor(0.0), atol=1e-6)
    assert torch.allclose(maps[0, 2][q], torch.tensor(1.0))


def test_last_rectangle_wins_where_they_overlap():
    maps = encode([[16, 16, 0.0, 12, 6], [16, 16, math.pi / 2 - 1e-6, 18, 6]])
    assert maps[0, 3, 16, 16].item() == np.float32(18 / SIZE)


def test_padding_rows_are_ignored():
    g = torch.tensor([[[16, 16, 0.0, 12, 6], [5, 5, 0.0, 12, 6]]], dtype=torch.float32)
    valid = torch.tensor([[True, False]])
    maps = encode_grasp_maps(g, valid, SIZE, SIZE, SIZE)
    assert torch.equal(maps, encode([[16, 16, 0.0, 12, 6]]))


def test_batched_encoding_matches_loop():
    rng = np.random.default_rng(0)
    g = rng.uniform([4, 4, -1.5, 4, 2], [28, 28, 1.5, 14, 7], size=(5, 3, 5)).astype(np.float32)
    valid = rng.random((5, 3)) > 0.3
    batched = encode_grasp_maps(torch.tensor(g), torch.tensor(valid), SIZE, SIZE, SIZE)
    for i in range(5):
        one = encode_grasp_maps(
            torch.tensor(g[i : i + 1]), torch.tensor(valid[i : i + 1]), SIZE, SIZE, SIZE
        )
        assert torch.equal(batched[i : i + 1], one)


@given(
    st.floats(6, 25),
    st.floats(6, 25),
    st.floats(-1.57, 1.57),
    st.floats(5, 14),
)
@settings(max_examples=150, deadline=None)
def test_round_trip_decodes_the_encoded_rectangle(cx, cy, theta, opening):
    g = [cx, cy, theta, opening, opening / 2]
    decoded, _ = decode_grasp_maps(
        encode([g]), 1, quality_sigma_px=1.0, width_scale=SIZE, jaw_ratio=0.5
    )
    pred = grasps_to_rectangles(decoded[0, 0])
    assert grasp_correct(pred, [grasps_to_rectangles(g)])


def test_decode_ranks_peaks_by_quality():
    maps = torch.zeros(1, 4, SIZE, SIZE)
    maps[0, 0, 5, 5] = 0.5
    maps[0, 0, 20, 25] = 1.0
    maps[0, 1] = 1.0
    maps[0, 3] = 0.25
    grasps, scores = decode_grasp_maps(
        maps, 2, quality_sigma_px=0.0, width_scale=SIZE, jaw_ratio=0.5
    )
    np.testing.assert_allclose(grasps[0, :, :2], [[25, 20], [5, 5]])
    assert scores[0, 0] > scores[0, 1]
    np.testing.assert_allclose(grasps[0, 0, 3:], [8, 4])
