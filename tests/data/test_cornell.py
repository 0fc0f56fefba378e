"""Cornell loader tests on the real fixture files (bad-input tests on a tiny written dataset)."""

import shutil

import numpy as np
import pytest

from fogl.data.cornell import (
    NAN_RECTANGLE,
    UNKNOWN_IMAGE,
    CornellImage,
    depth_from_point_cloud,
    index_cornell,
    read_cornell_image,
    read_object_names,
    read_rectangles,
    write_rectangles,
)
from fogl.data.images import read_depth_tiff
from fogl.data.issues import DataIssues
from fogl.data.prepare import prepare_cornell_folder
from fogl.errors import DataError

from . import formats


def test_nan_rectangles_are_skipped(fixtures):
    r132 = read_rectangles(fixtures / "cornell-nan" / "pcd0132cpos.txt")
    r165 = read_rectangles(fixtures / "cornell-nan" / "pcd0165cpos.txt")
    assert r132.shape == (3, 4, 2)  # 5 rectangles, 2 with NaN
    assert r165.shape == (2, 4, 2)  # 3 rectangles, 1 with NaN
    np.testing.assert_allclose(r132[0], [[283, 286.999], [284, 315], [313, 314], [312, 285.999]])
    np.testing.assert_allclose(r165[1, 0], [281, 269.267])
    assert np.isfinite(r132).all()


def test_nan_rectangles_are_counted_by_file_and_line(fixtures):
    issues = DataIssues()
    p132, p165 = (fixtures / "cornell-nan" / f"pcd{i}cpos.txt" for i in ("0132", "0165"))
    read_rectangles(p132, issues)
    read_rectangles(p165, issues)
    # 0132: rectangles of lines 9-12 and 13-16 hold NaN; 0165: lines 9-12
    assert issues.counts() == {str(p132): {NAN_RECTANGLE: 2}, str(p165): {NAN_RECTANGLE: 1}}
    assert issues.summary() == (
        f"3 {NAN_RECTANGLE} in 2 file(s): {p132} line 9; {p132} line 13; {p165} line 9"
    )


def test_prepare_reports_z_txt_lines_for_missing_images(tiny_root):
    with (tiny_root / "z.txt").open("a") as f:
        f.write("4242 9 Ghost 0\n")  # line 6: no image 4242 in the folder
    out = prepare_cornell_folder(tiny_root, 4, 4)
    assert out["issues"].counts() == {
        str(tiny_root / "z.txt"): {UNKNOWN_IMAGE: 1},
        str(tiny_root / "01" / "pcd0101cpos.txt"): {NAN_RECTANGLE: 1},  # its lines 5-8
    }
    assert f"{tiny_root / 'z.txt'} line 6" in out["issues"].summary()
    assert len(out["index"]) == 3


@pytest.fixture
def cornell_root(tmp_path, fixtures):
    """A Cornell-layout folder: the two real fixture images, small hand-written rectangle files,
    z.txt."""
    folder = tmp_path / "cornell" / "01"
    folder.mkdir(parents=True)
    for f in (fixtures / "cornell" / "01").iterdir():
        shutil.copy(f, folder / f.name)
    write_rectangles(
        folder / "pcd0100cpos.txt",
        np.array([[[300, 220], [300, 250], [340, 250], [340, 220]]], float),
    )
    write_rectangles(
        folder / "pcd0100cneg.txt",
        np.array([[[100, 100], [100, 120], [130, 120], [130, 100]]], float),
    )
    (folder / "pcd0101cpos.txt").write_text(
        "310 230\n310 260\n350 260\n350 230\nNaN NaN\n1 2\n3 4\nNaN NaN\n"
    )
    (tmp_path / "cornell" / "z.txt").write_text("100 1 Mug 0\n100 1 Mug 0\n101 1 Mug 0\n")
    return tmp_path / "cornell"


@pytest.fixture
def tiny_root(tmp_path):
    """A tiny Cornell folder in the real formats (``formats.py``); needs no real samples."""
    return formats.write_cornell(tmp_path / "tiny-cornell")


def test_index_and_read_real_images(cornell_root, fixtures):
    images = index_cornell(cornell_root)
    assert [im.image_id for im in images] == [100, 101]
    sample = read_cornell_image(images[0])
    assert sample["rgb"].shape == (480, 640, 3) and sample["rgb"].dtype == np.uint8
    assert sample["depth"].shape == (480, 640) and sample["depth"].dtype == np.float32
    np.testing.assert_array_equal(
        sample["depth"], read_depth_tiff(fixtures / "cornell" / "01" / "pcd0100d.tiff")
    )
    assert sample["positives"].shape == (1, 4, 2) and sample["negatives"].shape == (1, 4, 2)
    assert len(read_cornell_image(images[1])["positives"]) == 1  # the NaN rectangle is skipped
    assert read_object_names(cornell_root) == {100: "Mug", 101: "Mug"}


def test_rgb_channel_order_is_rgb(cornell_root):
    import cv2

    sample = read_cornell_image(index_cornell(cornell_root)[0])
    bgr = cv2.imread(str(cornell_root / "01" / "pcd0100r.png"))
    np.testing.assert_array_equal(sample["rgb"], bgr[..., ::-1])


def test_depth_from_point_cloud_when_tiff_is_absent(cornell_root, fixtures):
    depth = read_depth_tiff(fixtures / "cornell" / "01" / "pcd0101d.tiff")
    rows, cols = np.mgrid[0:480:3, 0:640:3]
    idx = (rows * 640 + cols).ravel()
    d = depth.flat[idx].astype(np.float64) * 1000.0  # millimetres along a viewing ray
    direction = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    pts = d[:, None] * direction
    header = (
        "# .PCD v.7 - Point Cloud Data file format\n"
        "VERSION .7\n"
        "FIELDS x y z rgb index\n"
        "SIZE 4 4 4 4 4\n"
        "TYPE F F F F U\n"
        "COUNT 1 1 1 1 1\n"
        "WIDTH {n}\n"
        "HEIGHT 1\n"
        "VIEWPOINT 0 0 0 1 0 0 0\n"
        "POINTS {n}\n"
        "DATA ascii\n"
    )
    body = "\n".join(f"{x:.4f} {y:.4f} {z:.4f} 4.2108e+06 {i}" for (x, y, z), i in zip(pts, idx))
    (cornell_root / "01" / "pcd0101d.tiff").unlink()
    (cornell_root / "01" / "pcd0101.txt").write_text(header.format(n=len(idx)) + body + "\n")
    raw = depth_from_point_cloud(cornell_root / "01" / "pcd0101.txt", (480, 640))
    np.testing.assert_allclose(raw.flat[idx], depth.flat[idx], rtol=1e-5)
    assert (raw == 0).sum() == 480 * 640 - len(idx)
    # through the loader: missing pixels are inpainted, so the image is complete and close to
    # the tiff
    sample = read_cornell_image(CornellImage(101, cornell_root / "01" / "pcd0101"))
    assert (sample["depth"] > 0).all()
    assert np.median(np.abs(sample["depth"] - depth)) < 0.01


class TestBadInput:
    def test_line_count_not_multiple_of_four(self, tmp_path):
        f = tmp_path / "pcd0100cpos.txt"
        f.write_text("1 2\n3 4\n5 6\n7 8\n9 10\n11 12\n")
        with pytest.raises(
            DataError,
            match=(
                r"pcd0100cpos.txt: 6 coordinate lines is not a multiple of 4; "
                r"the rectangle starting at line 5"
            ),
        ):
            read_rectangles(f)

    def test_malformed_line_is_named(self, tmp_path):
        f = tmp_path / "r.txt"
        f.write_text("1 2\n3 four\n5 6\n7 8\n")
        with pytest.raises(DataError, match=r"r.txt, line 2: expected two numbers"):
            read_rectangles(f)

    def test_missing_files(self, tmp_path, tiny_root):
        with pytest.raises(DataError, match="rectangle file not found"):
            read_rectangles(tmp_path / "nope.txt")
        (tiny_root / "01" / "pcd0100d.tiff").unlink()
        with pytest.raises(
            DataError, match=r"pcd0100d.tiff: depth not found, and no point cloud pcd0100.txt"
        ):
            read_cornell_image(index_cornell(tiny_root)[0])

    def test_corrupt_image(self, tiny_root):
        (tiny_root / "01" / "pcd0100r.png").write_bytes(b"not a png")
        with pytest.raises(DataError, match=r"pcd0100r.png: cannot decode image"):
            read_cornell_image(index_cornell(tiny_root)[0])

    def test_corrupt_depth(self, tiny_root):
        (tiny_root / "01" / "pcd0100d.tiff").write_bytes(b"II*\x00garbage")
        with pytest.raises(DataError, match=r"pcd0100d.tiff: cannot decode depth TIFF"):
            read_cornell_image(index_cornell(tiny_root)[0])

    def test_no_images(self, tmp_path):
        with pytest.raises(DataError, match="no Cornell images found"):
            index_cornell(tmp_path)

    def test_no_ztxt(self, tiny_root):
        (tiny_root / "z.txt").unlink()
        with pytest.raises(DataError, match="no z.txt found"):
            read_object_names(tiny_root)
