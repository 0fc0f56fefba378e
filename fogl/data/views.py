"""Exact test-time views: the eight symmetries of a square image (rotations by multiples of 90°
and their mirror images) with the image's rectangles moved exactly along.

Unlike train-time augmentation (:mod:`fogl.data.augment`), these views resample nothing: a view
is a permutation of the pixels, so its labels are as exact as the original's. Scoring a model on
``k`` views of a validation image measures it on ``k`` grasps of that image instead of one
(correlated, but not identical: the network is not equivariant to them), at no privacy cost.

Views are numbered in a fixed order, so ``k`` views are always the first ``k``: 0°, 180°, 90°,
270° clockwise, then the mirror image (left-right) of each. Coordinates are pixel centres,
``(x, y) = (column, row)`` of an ``S x S`` image (see :mod:`fogl.grasp.rectangles`).
"""

from __future__ import annotations

import numpy as np
import torch

from ..grasp import compose, transform_rectangles

N_VIEWS = 8
_QUARTER_TURNS = (0, 2, 1, 3)  # clockwise quarter turns of views 0-3 (4-7: the same, mirrored)


def view_matrix(view: int, size: int) -> np.ndarray:
    """``(2, 3)`` map taking a pixel of the original image to its place in view ``view``."""
    if not 0 <= view < N_VIEWS:
        raise ValueError(f"a view is 0..{N_VIEWS - 1}, got {view}")
    s = size - 1.0
    quarter = np.array([[0.0, -1.0, s], [1.0, 0.0, 0.0]])  # (x, y) -> (s - y, x): 90° clockwise
    m = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    for _ in range(_QUARTER_TURNS[view % 4]):
        m = compose(quarter, m)
    if view >= 4:
        m = compose(np.array([[-1.0, 0.0, s], [0.0, 1.0, 0.0]]), m)  # x -> s - x
    return m


def view_images(images: torch.Tensor, view: int) -> torch.Tensor:
    """View ``view`` of ``(B, C, S, S)`` images (the pixel permutation of :func:`view_matrix`)."""
    if images.shape[-1] != images.shape[-2]:
        raise ValueError(f"views need square images, got {tuple(images.shape[-2:])}")
    # torch.rot90 with k = -1 on (rows, columns) is one clockwise quarter turn on screen
    out = torch.rot90(images, -_QUARTER_TURNS[view % 4], dims=(-2, -1))
    return torch.flip(out, dims=(-1,)) if view >= 4 else out


def view_rectangles(rectangles: np.ndarray, view: int, size: int) -> np.ndarray:
    """``(..., 4, 2)`` rectangles of an ``size x size`` image, moved to view ``view``."""
    return transform_rectangles(rectangles, view_matrix(view, size)).astype(rectangles.dtype)
