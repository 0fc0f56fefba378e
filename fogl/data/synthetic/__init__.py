"""A synthetic grasping benchmark written in the exact Cornell (and Jacquard) on-disk layouts.

Neither dataset can be downloaded here, so the default pipeline renders one. What it keeps from the
real data:

* **Cornell** (:func:`write_synthetic_cornell`): 885 top-down RGB-D images of 640x480 on a white
  tabletop, with the real dataset's ids, object names and image counts, so the shipped category map
  gives Table I's 22 categories and counts. Each image shows one object drawn with its
  *category's* geometry, colours and depth profile, its positive rectangles on every part a
  gripper can take (e.g. bottles across the body or the neck, cups on the rim or around the body,
  toothbrushes at the handle end, sponges squeezed lengthwise or across), 3-8 of them (Cornell
  averages about 5.8).
* **Held-out views** (:func:`write_synthetic_heldout`): new views (pose, light) of every
  robot-category Cornell object instance, in a Cornell-layout folder of their own: a test set of
  the image-wise kind, large enough to measure with, that leaves the 885 images, the Table I
  counts and the splits as they are.
* **Jacquard** (:func:`write_synthetic_jacquard`): 1024x1024 scenes of CAD-like objects on a grey
  textured floor (the domain gap of the paper's Exp 3), with perfect and stereo depth, a mask, and
  Jacquard grasp lines with several jaw sizes per grasp.

Everything is deterministic from the seed (see :mod:`.streams`). Geometry is in raw image pixels;
heights in metres above the table.

Modules: :mod:`.shapes` (the shape language), :mod:`.grasps` (grasp conventions),
:mod:`.categories` (the 22 category recipes), :mod:`.render` (the rasteriser), :mod:`.cornell`
and :mod:`.jacquard` (the two layouts), :mod:`.streams` (random streams), :mod:`.output` (worker
processes, output folders).
"""

from .cornell import (
    CORNELL_HEIGHT,
    CORNELL_IDS,
    CORNELL_WIDTH,
    CornellImagePlan,
    default_cornell_plan,
    plan_cornell,
    plan_heldout,
    render_cornell_image,
    write_cornell_plans,
    write_synthetic_cornell,
    write_synthetic_heldout,
)
from .jacquard import JACQUARD_SIZE, render_jacquard_scene, write_synthetic_jacquard
from .output import directory_size_bytes

__all__ = [
    "CORNELL_HEIGHT",
    "CORNELL_IDS",
    "CORNELL_WIDTH",
    "JACQUARD_SIZE",
    "CornellImagePlan",
    "default_cornell_plan",
    "directory_size_bytes",
    "plan_cornell",
    "plan_heldout",
    "render_cornell_image",
    "render_jacquard_scene",
    "write_cornell_plans",
    "write_synthetic_cornell",
    "write_synthetic_heldout",
    "write_synthetic_jacquard",
]
