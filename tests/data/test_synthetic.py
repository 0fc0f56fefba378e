from collections import Counter

import numpy as np
import pytest

from fogl.config import DataConfig
from fogl.data.categories import TABLE_I, load_category_map, recategorise
from fogl.data.cornell import index_cornell, read_cornell_image, read_object_names
from fogl.data.jacquard import index_jacquard, read_jacquard_image
from fogl.data.prepare import prepare_jacquard_folder
from fogl.data.synthetic import (
    CORNELL_IDS,
    default_cornell_plan,
    plan_heldout,
    render_cornell_image,
    render_jacquard_scene,
    write_cornell_plans,
    write_synthetic_jacquard,
)
from fogl.data.synthetic.categories import build_instance
from fogl.grasp import rectangles_to_grasps

PLAN = default_cornell_plan(seed=0, views_per_object=4)


def one_per_category():
    seen = {}
    for p in PLAN:
        seen.setdefault(p.category, p)
    return [seen[key] for _, key, _ in TABLE_I]


def test_plan_uses_the_cornell_ids_and_table_i_counts():
    assert [p.image_id for p in PLAN] == list(CORNELL_IDS)
    assert Counter(p.category for p in PLAN) == {key: n for _, key, n in TABLE_I}
    # views of one object instance are consecutive, as in Cornell
    first_seen = {}
    for i, p in enumerate(PLAN):
        first_seen.setdefault(p.object_id, i)
        assert i - first_seen[p.object_id] == p.view


def test_rendering_is_deterministic():
    plan = PLAN[17]
    a, b = render_cornell_image(plan, seed=0), render_cornell_image(plan, seed=0)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    c = render_cornell_image(plan, seed=1)
    assert not np.array_equal(a["rgb"], c["rgb"])


@pytest.mark.parametrize("plan", one_per_category(), ids=lambda p: p.category)
def test_every_category_renders_a_graspable_object(plan):
    img = render_cornell_image(plan, seed=0)
    assert img["rgb"].shape == (480, 640, 3) and img["depth"].shape == (480, 640)
    assert 3 <= len(img["positives"]) <= 8
    g = rectangles_to_grasps(img["positives"])
    assert (g[:, 3] > 40).all() and (g[:, 3] < 200).all()  # openings in pixels
    # each grasp centre lies on or right next to the object (depth above the table)
    table = np.median(img["depth"])
    raised = img["depth"] < table - 0.004
    import cv2

    near = cv2.dilate(raised.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    c = np.round(g[:, :2]).astype(int)
    assert near[c[:, 1], c[:, 0]].mean() >= 0.5 or plan.category in ("cup&bowl", "tape", "cap")
    # the tabletop is white
    assert np.median(img["rgb"].reshape(-1, 3), axis=0).min() > 180


def test_written_layout_reads_back_through_the_loaders(tmp_path):
    plans = one_per_category()
    write_cornell_plans(tmp_path, plans, seed=0)
    images = index_cornell(tmp_path)
    assert [im.image_id for im in images] == sorted(p.image_id for p in plans)
    names = read_object_names(tmp_path)
    cats = recategorise(names, load_category_map())
    assert sorted(c.category for c in cats.values()) == sorted(p.category for p in plans)
    for im, plan in zip(images, sorted(plans, key=lambda p: p.image_id)):
        sample = read_cornell_image(im)
        direct = render_cornell_image(plan, seed=0)
        np.testing.assert_array_equal(sample["rgb"], direct["rgb"])
        np.testing.assert_array_equal(sample["depth"], direct["depth"])
        np.testing.assert_allclose(sample["positives"], direct["positives"], atol=6e-4)


def test_jacquard_layout_reads_back(tmp_path):
    assert write_synthetic_jacquard(tmp_path, seed=0, objects=2, scenes_per_object=2) == 4
    scenes = index_jacquard(tmp_path)
    assert len(scenes) == 4
    sample = read_jacquard_image(scenes[0], "stereo")
    direct = render_jacquard_scene(0, 0, seed=0)
    np.testing.assert_array_equal(sample["rgb"], direct["rgb"])
    assert sample["rgb"].shape == (1024, 1024, 3)
    assert len(sample["positives"]) == len(direct["grasps"])
    # a different domain: the floor is grey, not a white table
    assert np.median(sample["rgb"]) < 200


def test_a_small_jacquard_render_is_the_large_scene_scaled(tmp_path):
    big = render_jacquard_scene(5, 1, seed=0)
    small = render_jacquard_scene(5, 1, seed=0, size=256)
    assert small["rgb"].shape == (256, 256, 3) and small["stereo"].shape == (256, 256)
    # the same draws: every grasp line's lengths / 4, its angle unchanged
    k = np.array([0.25, 0.25, 1.0, 0.25, 0.25])
    np.testing.assert_allclose(small["grasps"], big["grasps"] * k, rtol=1e-12, atol=1e-9)
    # the object covers the same share of the image and lies in the same place
    assert small["mask"].mean() == pytest.approx(big["mask"].mean(), rel=0.05)
    centre = [np.argwhere(s["mask"]).mean(axis=0) / len(s["mask"]) for s in (small, big)]
    np.testing.assert_allclose(centre[0], centre[1], atol=0.01)
    assert write_synthetic_jacquard(tmp_path, seed=0, objects=1, scenes_per_object=1, size=64) == 1
    assert read_jacquard_image(index_jacquard(tmp_path)[0])["rgb"].shape == (64, 64, 3)


def test_prepare_crops_a_small_jacquard_render_at_the_same_fraction(tmp_path):
    for size in (1024, 256):
        write_synthetic_jacquard(tmp_path / str(size), 0, 2, 1, size=size)
    big, small = (
        prepare_jacquard_folder(tmp_path / str(size), 512, 32, "perfect") for size in (1024, 256)
    )
    for a, b in zip(big["rectangles"], small["rectangles"]):
        # the same grasps in the 32 px crop, to the crop origin's rounding: whole pixels of the
        # render, one 256 px pixel = 0.25 working px
        np.testing.assert_allclose(a, b, atol=0.25)
    for a, b in zip(big["rgb"], small["rgb"]):
        assert np.abs(a.astype(int) - b.astype(int)).mean() < 6  # and about the same picture


def test_heldout_views_are_new_views_of_the_same_instances(tmp_path):
    heldout = plan_heldout(PLAN, 3)
    # every robot-category instance; the server's "others" are never scored, so get no views
    instances = {
        p.object_id: (p.object_name, p.category) for p in PLAN if "others" not in p.category
    }
    assert len(instances) == 184 and len(heldout) == 3 * len(instances)
    assert {p.object_id: (p.object_name, p.category) for p in heldout} == instances
    assert len({p.image_id for p in heldout}) == len(heldout) and heldout[0].image_id == 100
    # a held-out view draws its own pose: the same instance, another image
    first = next(p for p in PLAN if p.object_id == heldout[0].object_id)
    seen, new = render_cornell_image(first, seed=0), render_cornell_image(heldout[0], seed=0)
    assert not np.array_equal(seen["rgb"], new["rgb"])
    assert not np.allclose(seen["positives"].mean(axis=(0, 1)), new["positives"].mean(axis=(0, 1)))
    np.testing.assert_array_equal(
        render_cornell_image(heldout[0], seed=0)["rgb"], new["rgb"]
    )  # deterministic
    # written into <root>/heldout, a folder the loader of <root> leaves out
    main = one_per_category()[:2]
    write_cornell_plans(tmp_path, main, seed=0)
    write_cornell_plans(tmp_path / "heldout", plan_heldout(main, 2), seed=0)
    assert [im.image_id for im in index_cornell(tmp_path)] == sorted(p.image_id for p in main)
    assert set(read_object_names(tmp_path)) == {p.image_id for p in main}
    assert len(index_cornell(tmp_path / "heldout")) == 4
    assert DataConfig(tmp_path, tmp_path, None, "perfect").heldout_dir == tmp_path / "heldout"
    assert DataConfig(tmp_path / "heldout", tmp_path, None, "perfect").heldout_dir is None


# Where each category is grasped, in its object's own frame (x along its main axis, lengths in
# object lengths): the convention its annotators share, and what docs/data.md grounds. Look-alike
# categories differ on purpose: the flat rectangles box, sponge and lock are grasped end to end
# (the opening along x), snack and electronics across; the long objects at different ends.
ALONG, ACROSS = 0.0, np.pi / 2
ORIENTATION = {
    "box": ALONG,
    "sponge": ALONG,
    "lock": ALONG,
    "snack": ACROSS,
    "electronics": ACROSS,
    "bottle": ACROSS,
    "cooking": ACROSS,
    "toothbrush": ACROSS,
    "toothpaste": ACROSS,
    "tools": ACROSS,
    "shoes": ACROSS,
}
# (lowest, highest) grasp centre along x, as a fraction of the object's extent along x
PLACE = {
    "bottle": (0.3, 0.5),  # the neck, below the cap
    "toothpaste": (-0.5, -0.25),  # the crimped end, away from the cap
    "toothbrush": (-0.5, -0.15),  # the handle end
    "cooking": (-0.5, 0.0),  # the handle, away from the head
    "tools": (-0.5, -0.05),  # the handle
    "shoes": (-0.5, -0.15),  # the heel
}


def _x_range(model) -> tuple[float, float]:
    """The object's extent along its own x axis (px), over all its parts."""
    lo, hi = [], []
    for p in model.parts:
        if p.kind == "poly":
            lo.append(p.points[:, 0].min())
            hi.append(p.points[:, 0].max())
        else:
            lo.append(p.cx - p.a)
            hi.append(p.cx + p.a)
    return min(lo), max(hi)


@pytest.mark.parametrize("plan", one_per_category(), ids=lambda p: p.category)
def test_each_category_has_one_grasp_convention(plan):
    """Every instance of a category is grasped the same way: the same orientation in its own
    frame and, for long objects, the same end."""
    for seed in range(5):
        model = build_instance(plan.category, plan.object_name, np.random.default_rng(seed))
        g = np.array(model.grasps)
        assert len(g) >= 3
        if plan.category in ORIENTATION:
            turn = np.abs(((g[:, 2] - ORIENTATION[plan.category]) + np.pi / 2) % np.pi - np.pi / 2)
            assert turn.max() < 0.35, (plan.category, turn)  # within 20 degrees of its convention
        if plan.category in PLACE:
            x0, x1 = _x_range(model)
            lo, hi = PLACE[plan.category]
            rel = (g[:, 0] - (x0 + x1) / 2) / (x1 - x0)
            assert (rel >= lo).all() and (rel <= hi).all(), (plan.category, rel)
