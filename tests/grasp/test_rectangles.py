import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fogl.grasp import (
    angle_difference,
    apply_affine,
    compose,
    crop_resize_matrix,
    grasps_to_rectangles,
    rectangles_to_grasps,
    rotation_matrix,
    scale_matrix,
    transform_rectangles,
    wrap_angle,
)

finite = dict(allow_nan=False, allow_infinity=False)
grasps = st.tuples(
    st.floats(-100, 100, **finite),
    st.floats(-100, 100, **finite),
    st.floats(-1.5707, 1.5707, **finite),
    st.floats(1, 50, **finite),
    st.floats(1, 50, **finite),
)


def test_known_rectangle_layout():
    r = grasps_to_rectangles([10, 20, 0.0, 8, 4])
    # opening along +x (p1 -> p2), plate edge p0 -> p1 along +y with the jaw size
    np.testing.assert_allclose(r, [[6, 18], [6, 22], [14, 22], [14, 18]])


def test_vertical_grasp():
    r = grasps_to_rectangles([0, 0, math.pi / 2 - 1e-12, 10, 2])
    np.testing.assert_allclose(r[2] - r[1], [0, 10], atol=1e-9)


@given(grasps)
@settings(max_examples=200, deadline=None)
def test_round_trip(g):
    back = rectangles_to_grasps(grasps_to_rectangles(g))
    np.testing.assert_allclose(back[[0, 1, 3, 4]], np.array(g)[[0, 1, 3, 4]], atol=1e-9)
    assert angle_difference(back[2], g[2]) < 1e-9


def test_wrap_angle_range():
    t = wrap_angle(np.linspace(-10, 10, 1001))
    assert t.min() >= -math.pi / 2 and t.max() < math.pi / 2
    assert wrap_angle(math.pi / 2) == pytest.approx(-math.pi / 2)


def test_angle_difference_known_values():
    assert angle_difference(math.radians(89), math.radians(-89)) == pytest.approx(math.radians(2))
    assert angle_difference(0.0, math.pi) == pytest.approx(0.0, abs=1e-12)
    assert angle_difference(0.0, math.pi / 2) == pytest.approx(math.pi / 2)


def test_rotation_adds_to_theta():
    g = np.array([30.0, 40.0, 0.3, 12.0, 5.0])
    m = rotation_matrix(0.5, (32, 32))
    back = rectangles_to_grasps(transform_rectangles(grasps_to_rectangles(g), m))
    assert angle_difference(back[2], 0.8) < 1e-9
    np.testing.assert_allclose(back[3:], g[3:])


def test_scale_keeps_image_edges():
    m = scale_matrix(32 / 640)
    np.testing.assert_allclose(
        apply_affine([[-0.5, -0.5], [639.5, 479.5]], m), [[-0.5, -0.5], [31.5, 23.5]]
    )


def test_crop_resize_maps_window_to_output():
    m = crop_resize_matrix(100, 50, 200, 32)
    np.testing.assert_allclose(
        apply_affine([[99.5, 49.5], [299.5, 249.5]], m), [[-0.5, -0.5], [31.5, 31.5]]
    )
    g = rectangles_to_grasps(transform_rectangles(grasps_to_rectangles([200, 150, 0.2, 50, 25]), m))
    np.testing.assert_allclose(g[3:], [8, 4])


def test_compose_order():
    a = rotation_matrix(0.4, (0, 0))
    b = scale_matrix(2.0)
    p = np.array([[3.0, -1.0]])
    np.testing.assert_allclose(apply_affine(p, compose(a, b)), apply_affine(apply_affine(p, b), a))
