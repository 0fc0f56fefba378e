import numpy as np
import pytest

from fogl.data.prepared import crop_window, load_prepared, prepare_image, write_prepared
from fogl.errors import ConfigError, DataError
from fogl.grasp import grasps_to_rectangles, rectangles_to_grasps


def test_crop_window_centres_on_the_grasps_and_stays_inside():
    rect = grasps_to_rectangles([[320, 240, 0, 40, 20]])
    assert crop_window(rect, (480, 640), 240) == (200, 120)
    corner = grasps_to_rectangles([[10, 470, 0, 40, 20]])
    assert crop_window(corner, (480, 640), 240) == (0, 240)
    with pytest.raises(ConfigError, match="crop_px = 500 is larger"):
        crop_window(rect, (480, 640), 500)


def test_prepare_image_maps_rectangles_with_the_pixels():
    rgb = np.full((480, 640, 3), 230, np.uint8)
    depth = np.full((480, 640), 0.7, np.float32)
    rgb[232:248, 312:328] = (255, 0, 0)  # a 16 px red square centred on (319.5, 239.5)
    depth[232:248, 312:328] = 0.6
    rects = grasps_to_rectangles([[319.5, 239.5, 0.0, 64, 32]])
    small_rgb, small_depth, small_rects = prepare_image(rgb, depth, rects, crop_px=240, size_px=32)
    assert small_rgb.shape == (3, 32, 32) and small_depth.shape == (1, 32, 32)
    g = rectangles_to_grasps(small_rects[0])
    # the crop is [200, 440) x [120, 360); scale 32/240
    np.testing.assert_allclose(
        g[[0, 1, 3, 4]], [15.5, 15.5, 64 * 32 / 240, 32 * 32 / 240], atol=1e-6
    )
    red = small_rgb[0].astype(int) - small_rgb[1]
    ys, xs = np.nonzero(red > 100)
    assert abs(xs.mean() - g[0]) < 0.6 and abs(ys.mean() - g[1]) < 0.6
    assert small_depth.min() < 0 < small_depth.max() and abs(small_depth.mean()) < 1e-6


def test_write_load_round_trip_is_byte_stable(tmp_path):
    rng = np.random.default_rng(0)
    rgb = [rng.integers(0, 255, (3, 8, 8), dtype=np.uint8) for _ in range(3)]
    depth = [rng.normal(size=(1, 8, 8)).astype(np.float32) for _ in range(3)]
    rects = [grasps_to_rectangles(rng.uniform(1, 6, (k, 5))).astype(np.float32) for k in (1, 3, 2)]
    index = [
        {"image_id": i, "object_name": "Mug", "category": "cup&bowl", "large_category": "home"}
        for i in range(3)
    ]
    for out in ("a", "b"):
        write_prepared(tmp_path / out, rgb, depth, rects, index, {"size_px": 8})
    for f in ("rgb.npy", "depth.npy", "rectangles.npy", "index.csv", "meta.json"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
    ds = load_prepared(tmp_path / "a")
    assert len(ds) == 3 and ds.rectangles.shape == (3, 3, 4, 2)
    np.testing.assert_array_equal(ds.positives(0), rects[0])
    assert ds.categories == ["cup&bowl"] * 3


def test_load_errors(tmp_path):
    with pytest.raises(DataError, match="prepared dataset folder not found"):
        load_prepared(tmp_path / "missing")
    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "rgb.npy").write_bytes(b"junk")
    with pytest.raises(DataError, match=r"rgb.npy: not a readable .npy array"):
        load_prepared(tmp_path / "p")


def test_prepared_at_size_prepares_only_where_no_root_has_the_size(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from fogl.data import prepare
    from fogl.io import write_json

    calls = []

    def fake_prepare(data, cfg, cornell, heldout, jacquard):  # records and writes the meta
        calls.append((cornell, heldout, jacquard))
        write_json(cornell / "meta.json", {"size_px": cfg.size_px})

    monkeypatch.setattr(prepare, "prepare_datasets", fake_prepare)
    pipeline, into = tmp_path / "prepared", tmp_path / "other"
    write_json(pipeline / "cornell" / "meta.json", {"size_px": 32})
    at = lambda size: prepare.prepared_at_size(pipeline, None, SimpleNamespace(size_px=size), into)

    assert at(32) == pipeline and calls == []  # the pipeline's own size: nothing prepared
    assert at(24) == into
    assert calls == [(into / "cornell", into / "cornell-heldout", into / "jacquard")]
    assert at(24) == into and len(calls) == 1  # prepared once, then kept
    assert at(16) == into and len(calls) == 2  # another size: prepared again
