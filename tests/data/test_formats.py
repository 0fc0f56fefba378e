"""Known-answer tests of the Cornell and Jacquard loaders on tiny datasets in the real formats.

The datasets are written by ``tests/data/formats.py`` with hand-chosen values; the expected
answers below are written out by hand too, so a loader change that moves a corner, swaps a channel
or reorders images fails here without the real samples.
"""

import math
import re

import numpy as np
import pytest

from fogl.data.categories import ObjectCategory, load_category_map, recategorise
from fogl.data.cornell import (
    depth_from_point_cloud,
    index_cornell,
    read_cornell_image,
    read_object_names,
    read_rectangles,
)
from fogl.data.images import read_depth_tiff
from fogl.data.jacquard import index_jacquard, read_grasps, read_jacquard_image
from fogl.errors import DataError

from . import formats
from .formats import OBJECT_A, OBJECT_B


@pytest.fixture
def cornell(tmp_path):
    """A tiny Cornell folder: images 100 and 101 in ``01/``, image 1000 in ``10/``."""
    return formats.write_cornell(tmp_path / "cornell")


@pytest.fixture
def jacquard(tmp_path):
    """A tiny Jacquard folder: object A with scenes 0, 2, 10 and object B with scene 0."""
    return formats.write_jacquard(tmp_path / "jacquard")


def cornell_image(root, image_id):
    return next(im for im in index_cornell(root) if im.image_id == image_id)


def error_at(path, line):
    """A ``pytest.raises`` pattern for a message naming ``path`` and ``line``."""
    return re.escape(f"{path}, line {line}:")


def test_helper_writes_the_real_samples_tiff_compressions(cornell, jacquard):
    """Cornell depth TIFFs are uncompressed, Jacquard ones LZW, like the real samples."""
    assert formats.tiff_compression(cornell / "01" / "pcd0100d.tiff") == formats.TIFF_NONE
    scene = jacquard / OBJECT_A / f"0_{OBJECT_A}"
    for kind in ("perfect", "stereo"):
        assert formats.tiff_compression(f"{scene}_{kind}_depth.tiff") == formats.TIFF_LZW


# --- Cornell ---------------------------------------------------------------------------------


def test_cornell_index_finds_ids_across_the_numbered_folders(cornell):
    images = index_cornell(cornell)
    assert [im.image_id for im in images] == [100, 101, 1000]
    assert [im.prefix.relative_to(cornell).as_posix() for im in images] == [
        "01/pcd0100",
        "01/pcd0101",
        "10/pcd1000",
    ]


def test_cornell_rgb_shape_and_channel_order(cornell):
    rgb = read_cornell_image(cornell_image(cornell, 100))["rgb"]
    assert rgb.shape == (4, 6, 3) and rgb.dtype == np.uint8
    assert rgb[0, 0].tolist() == [0, 100, 200]
    assert rgb[3, 5].tolist() == [35, 100, 200]
    assert read_cornell_image(cornell_image(cornell, 1000))["rgb"][2, 1].tolist() == [21, 247, 200]


def test_cornell_depth_tiff_values_are_read_exactly(cornell):
    depth = read_cornell_image(cornell_image(cornell, 100))["depth"]
    assert depth.shape == (4, 6) and depth.dtype == np.float32
    expected = [
        [0.70, 0.70, 0.69, 0.69, 0.70, 0.70],
        [0.70, 0.65, 0.64, 0.64, 0.65, 0.70],
        [0.70, 0.65, 0.62, 0.62, 0.65, 0.70],
        [0.70, 0.70, 0.70, 0.70, 0.70, 0.70],
    ]
    np.testing.assert_array_equal(depth, np.array(expected, np.float32))


def test_cornell_missing_depth_pixel_is_inpainted(cornell):
    """Image 101's TIFF has a 0 at row 1, column 3 amid 0.8 m; the loader fills it with 0.8."""
    image = cornell_image(cornell, 101)
    raw = read_depth_tiff(image.depth_path)
    assert raw[1, 3] == 0 and (np.delete(raw.ravel(), 6 + 3) == np.float32(0.8)).all()
    np.testing.assert_allclose(read_cornell_image(image)["depth"], 0.8, atol=1e-6)


def test_cornell_depth_from_the_point_cloud_when_there_is_no_tiff(cornell):
    """Image 1000 has only ``pcd1000.txt``: depth is each point's distance in metres."""
    image = cornell_image(cornell, 1000)
    assert not image.depth_path.exists() and image.pcd_path.is_file()
    expected = [
        [0.65, 0.65, 0.65, 0.65, 0.65, 0.65],
        [0.65, 0.65, 0.60, 0.60, 0.65, 0.65],
        [0.65, 0.65, 0.50, 0.50, 0.65, 0.65],
        [0.65, 0.65, 0.65, 0.65, 0.65, 0.00],  # pixel 23 has no point
    ]
    raw = depth_from_point_cloud(image.pcd_path, (4, 6))
    np.testing.assert_allclose(raw, expected, rtol=1e-6)
    loaded = read_cornell_image(image)["depth"]
    np.testing.assert_allclose(loaded[3, 5], 0.65, atol=1e-6)
    np.testing.assert_allclose(loaded[:3], np.array(expected)[:3], rtol=1e-6)


def test_cornell_rectangle_corners_are_read_as_written(cornell):
    first = read_cornell_image(cornell_image(cornell, 100))
    np.testing.assert_array_equal(
        first["positives"],
        [
            [[2, 1], [2, 3], [5, 3], [5, 1]],
            [[1.5, 0.25], [1.5, 2.75], [4.5, 2.75], [4.5, 0.25]],
        ],
    )
    np.testing.assert_array_equal(first["negatives"], [[[0, 0], [0, 1], [1, 1], [1, 0]]])
    assert first["positives"].dtype == np.float64
    last = read_cornell_image(cornell_image(cornell, 1000))
    np.testing.assert_array_equal(last["positives"], [[[1, 0.999], [1, 3], [4, 3], [4, 0.999]]])


def test_cornell_rectangle_with_nan_is_dropped_and_the_rest_kept(cornell):
    sample = read_cornell_image(cornell_image(cornell, 101))
    np.testing.assert_array_equal(
        sample["positives"], [[[3.25, 0.5], [3.25, 2.5], [5.75, 2.5], [5.75, 0.5]]]
    )
    np.testing.assert_array_equal(
        sample["negatives"],
        [[[0, 2], [0, 3], [2, 3], [2, 2]], [[4, 2], [4, 3], [6, 3], [6, 2]]],
    )


def test_cornell_object_names_and_their_categories(cornell):
    """The first z.txt line of each image names it; the shipped map gives the category."""
    names = read_object_names(cornell)
    assert names == {100: "Mug", 101: "Scissors", 1000: "Stapler"}
    assert recategorise(names, load_category_map()) == {
        100: ObjectCategory("home", "cup&bowl"),
        101: ObjectCategory("office", "scissors"),
        1000: ObjectCategory("office", "office_others"),
    }


def test_cornell_object_names_from_ztxt_inside_an_image_folder(cornell):
    (cornell / "z.txt").rename(cornell / "10" / "z.txt")
    assert read_object_names(cornell) == {100: "Mug", 101: "Scissors", 1000: "Stapler"}


class TestMalformedCornell:
    @pytest.mark.parametrize(
        ("text", "count", "start"),
        [
            ("2 1 \n2 3 \n5 3 \n5 1\n1.5 0.25 \n", 5, 5),
            ("2 1 \n2 3 \n5 3 \n", 3, 1),
            ("2 1 \n2 3 \n\n5 3 \n5 1\n1.5 0.25 \n1.5 2.75 \n", 6, 6),
        ],
        ids=["five-lines", "three-lines", "blank-line-counted-in-line-numbers"],
    )
    def test_rectangle_file_with_an_incomplete_rectangle(self, cornell, text, count, start):
        path = cornell_image(cornell, 100).positive_path
        path.write_text(text)
        message = (
            f"{path}: {count} coordinate lines is not a multiple of 4; "
            f"the rectangle starting at line {start} is incomplete"
        )
        with pytest.raises(DataError, match=re.escape(message)):
            read_cornell_image(cornell_image(cornell, 100))

    @pytest.mark.parametrize(
        ("line", "bad"),
        [(2, "2 x"), (3, "5,3"), (4, "5 1 0")],
        ids=["non-numeric", "comma", "three-numbers"],
    )
    def test_rectangle_file_with_a_bad_line(self, cornell, line, bad):
        path = cornell_image(cornell, 100).positive_path
        lines = formats.CORNELL_POSITIVES[100].splitlines()
        lines[line - 1] = bad
        path.write_text("\n".join(lines) + "\n")
        with pytest.raises(DataError, match=error_at(path, line) + " expected two numbers 'x y'"):
            read_rectangles(path)
        with pytest.raises(DataError, match=error_at(path, line)):
            read_cornell_image(cornell_image(cornell, 100))

    def test_bad_negative_rectangle_file_is_named(self, cornell):
        path = cornell_image(cornell, 101).negative_path
        path.write_text("0 2 \n0 3 \n2 three \n2 2\n")
        with pytest.raises(DataError, match=error_at(path, 3)):
            read_cornell_image(cornell_image(cornell, 101))

    def test_ztxt_with_a_non_integer_image_id(self, cornell):
        path = cornell / "z.txt"
        path.write_text("100 1 Mug 0\npcd0101 2 Scissors 3\n")
        with pytest.raises(DataError, match=error_at(path, 2) + " image id 'pcd0101'"):
            read_object_names(cornell)

    def test_ztxt_with_too_few_fields(self, cornell):
        path = cornell / "z.txt"
        path.write_text("100 1 Mug 0\n\n101 2\n")
        with pytest.raises(DataError, match=error_at(path, 3)):
            read_object_names(cornell)

    def test_point_cloud_with_a_bad_point_line(self, cornell):
        image = cornell_image(cornell, 1000)
        lines = image.pcd_path.read_text().splitlines()
        bad_line = formats.PCD_HEADER_LINES + 2
        lines[bad_line - 1] = "0 250 600 4.2108e+06"
        image.pcd_path.write_text("\n".join(lines) + "\n")
        pattern = error_at(image.pcd_path, bad_line) + " expected 'x y z rgb index'"
        with pytest.raises(DataError, match=pattern):
            read_cornell_image(image)


# --- Jacquard --------------------------------------------------------------------------------


def scene(root, object_id, number):
    wanted = (object_id, str(number))
    return next(s for s in index_jacquard(root) if (s.object_id, s.scene) == wanted)


def test_jacquard_index_sorts_objects_then_scene_numbers(jacquard):
    scenes = index_jacquard(jacquard)
    assert [(s.object_id, s.scene) for s in scenes] == [
        (OBJECT_A, "0"),
        (OBJECT_A, "2"),
        (OBJECT_A, "10"),
        (OBJECT_B, "0"),
    ]
    assert scenes[2].prefix == jacquard / OBJECT_A / f"10_{OBJECT_A}"


def test_jacquard_grasp_lines_with_crlf_are_read_in_radians(jacquard):
    grasps = read_grasps(scene(jacquard, OBJECT_A, 0).grasps_path)
    np.testing.assert_allclose(grasps, [[2.5, 2, 0, 3, 1], [2.5, 2, math.pi / 2, 2, 1.5]])
    thetas = read_grasps(scene(jacquard, OBJECT_A, 10).grasps_path)[:, 2]
    np.testing.assert_allclose(thetas, -math.pi / 6)


def test_jacquard_grasps_become_rectangles_with_known_corners(jacquard):
    """Centre (2.5, 2): theta 0, opening 3, jaw 1 spans x 1..4, y 1.5..2.5; theta 90, opening 2,
    jaw 1.5 spans x 1.75..3.25, y 1..3 (corners in Cornell order, p1 -> p2 along the opening)."""
    positives = read_jacquard_image(scene(jacquard, OBJECT_A, 0))["positives"]
    np.testing.assert_allclose(
        positives,
        [
            [[1, 1.5], [1, 2.5], [4, 2.5], [4, 1.5]],
            [[3.25, 1], [1.75, 1], [1.75, 3], [3.25, 3]],
        ],
        atol=1e-12,
    )


def test_jacquard_negative_theta_opens_up_the_image(jacquard):
    """theta = -30 degrees in image coordinates (y down): the opening edge p1 -> p2 goes right
    and up."""
    rect = read_jacquard_image(scene(jacquard, OBJECT_A, 10))["positives"][0]
    opening = rect[2] - rect[1]
    np.testing.assert_allclose(opening, [2.5 * math.cos(math.pi / 6), -2.5 * 0.5], atol=1e-12)


def test_jacquard_images_mask_and_perfect_depth(jacquard):
    sample = read_jacquard_image(scene(jacquard, OBJECT_A, 2), "perfect")
    assert sample["rgb"].shape == (5, 5, 3) and sample["rgb"].dtype == np.uint8
    assert sample["rgb"][4, 1].tolist() == [200, 50, 2]
    assert sample["mask"].dtype == bool
    assert sample["mask"].sum() == 7 and sample["mask"][3, 2] and not sample["mask"][3, 1]
    assert sample["depth"].shape == (5, 5) and sample["depth"].dtype == np.float32
    perfect = np.array(formats.JACQUARD_PERFECT_DEPTH, np.float32)
    np.testing.assert_array_equal(sample["depth"], perfect)
    assert sample["depth"][2, 2] == np.float32(1.40)


def test_jacquard_stereo_failed_match_is_inpainted(jacquard):
    """Stereo depth is -1 at row 2, column 2; the loader fills it from its neighbours."""
    image = scene(jacquard, OBJECT_B, 0)
    assert read_depth_tiff(image.depth_path("stereo"))[2, 2] == -1
    depth = read_jacquard_image(image, "stereo")["depth"]
    assert 1.411 <= depth[2, 2] <= 1.421
    others = np.ones((5, 5), bool)
    others[2, 2] = False
    expected = (np.array(formats.JACQUARD_PERFECT_DEPTH) + 0.001).astype(np.float32)
    np.testing.assert_array_equal(depth[others], expected[others])


class TestMalformedJacquard:
    @pytest.mark.parametrize(
        "bad",
        ["2.5;2;ninety;2;1.5", "2.5,2,90,2,1.5", "2.5;2;90;2"],
        ids=["non-numeric", "commas", "four-fields"],
    )
    def test_grasp_file_with_a_bad_line(self, jacquard, bad):
        path = scene(jacquard, OBJECT_A, 0).grasps_path
        path.write_bytes(f"2.5;2;0;3;1\r\n{bad}\r\n".encode())
        pattern = error_at(path, 2) + " expected 'x;y;theta;opening;jaw_size'"
        with pytest.raises(DataError, match=pattern):
            read_jacquard_image(scene(jacquard, OBJECT_A, 0))

    def test_grasp_file_without_grasps(self, jacquard):
        path = scene(jacquard, OBJECT_B, 0).grasps_path
        path.write_bytes(b"\r\n")
        with pytest.raises(DataError, match=re.escape(f"{path}: no grasp lines")):
            read_grasps(path)
