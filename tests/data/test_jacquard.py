"""Jacquard loader tests on the real fixture files."""

import math

import numpy as np
import pytest

from fogl.data.jacquard import index_jacquard, read_grasps, read_jacquard_image
from fogl.errors import DataError
from fogl.grasp import rectangles_to_grasps

from . import formats


def test_index_real_fixtures(fixtures):
    scenes = index_jacquard(fixtures / "jacquard")
    assert len(scenes) == 4
    assert {s.object_id for s in scenes} == {
        "1a9fa4c269cfcc1b738e43095496b061",
        "2206259551e94d263321831d2245cf06",
    }
    assert [s.scene for s in scenes[:2]] == ["0", "1"]


def test_read_real_scene(fixtures):
    scene = index_jacquard(fixtures / "jacquard")[0]
    grasps = read_grasps(scene.grasps_path)
    assert grasps.shape == (127, 5)
    np.testing.assert_allclose(
        grasps[0], [470.14815, 253.89551, math.radians(68.2615), 25.5, 25.6211]
    )
    sample = read_jacquard_image(scene, "stereo")
    assert sample["rgb"].shape == (1024, 1024, 3)
    assert (
        sample["depth"].shape == (1024, 1024) and (sample["depth"] > 0).all()
    )  # stereo -1 holes inpainted
    assert sample["mask"].dtype == bool and 0 < sample["mask"].mean() < 0.5
    back = rectangles_to_grasps(sample["positives"])
    np.testing.assert_allclose(back[:, [0, 1, 3, 4]], grasps[:, [0, 1, 3, 4]], atol=1e-6)


def test_angle_convention_opening_crosses_the_object(fixtures):
    """theta is the opening direction in image coordinates (y down): the fingertips, at the ends
    of the opening, land off the object, while the same points turned by 90 degrees mostly land
    on it."""
    for scene in index_jacquard(fixtures / "jacquard"):
        sample = read_jacquard_image(scene)
        mask = sample["mask"]
        g = rectangles_to_grasps(sample["positives"])
        assert mask[np.round(g[:, 1]).astype(int), np.round(g[:, 0]).astype(int)].mean() > 0.8

        def off_object(turn, g=g, mask=mask):
            u = np.stack([np.cos(g[:, 2] + turn), np.sin(g[:, 2] + turn)], axis=1)
            ends = (
                np.round(
                    np.concatenate([g[:, :2] + 0.5 * g[:, 3:4] * u, g[:, :2] - 0.5 * g[:, 3:4] * u])
                )
                .astype(int)
                .clip(0, 1023)
            )
            return 1 - mask[ends[:, 1], ends[:, 0]].mean()

        assert off_object(0.0) > 0.7
        assert off_object(math.pi / 2) < 0.35


def test_bad_grasp_line(tmp_path):
    f = tmp_path / "0_x_grasps.txt"
    f.write_text("1;2;3;4;5\n1;2;3;4\n")
    with pytest.raises(
        DataError, match=r"0_x_grasps.txt, line 2: expected 'x;y;theta;opening;jaw_size'"
    ):
        read_grasps(f)


def test_unknown_depth_kind(tmp_path):
    """A depth kind other than perfect or stereo is refused (on a tiny written dataset)."""
    root = formats.write_jacquard(tmp_path / "jacquard")
    with pytest.raises(DataError, match="depth kind"):
        read_jacquard_image(index_jacquard(root)[0], "lidar")
