"""Grasp rectangle geometry.

Conventions used everywhere in FOGL (and stated again where they matter):

* **Pixel coordinates** are ``(x, y)`` = (column, row), in pixels, with the origin at the
  *centre* of the top-left pixel (the convention of OpenCV and of GG-CNN's polygon fill), so
  pixel ``(row r, column c)`` is centred on ``(x=c, y=r)``. The y axis points down.
* A **rectangle** is a ``(4, 2)`` float array of ``(x, y)`` corners in Cornell file order:
  ``p0 -> p1`` is a gripper-plate edge (its length is the *jaw size*) and ``p1 -> p2`` runs along
  the opening, the line on which the fingers close (its length is the *opening*). Batches have
  shape ``(..., 4, 2)``.
* A **grasp** is the 5-vector ``(cx, cy, theta, opening, jaw)``: centre in pixels, ``theta`` in
  radians = direction of the opening in image coordinates (x right, y down, so a positive angle
  turns clockwise on screen), wrapped to ``[-pi/2, pi/2)`` because a parallel-jaw grasp is
  symmetric under a half turn; opening and jaw size in pixels. Batches have shape ``(..., 5)``.
* **Affine maps** are ``(2, 3)`` float arrays ``M`` sending a point ``p`` to
  ``M[:, :2] @ p + M[:, 2]`` (the same matrices ``cv2.warpAffine`` takes), composed with
  :func:`compose`.
"""

from __future__ import annotations

import numpy as np

# Indices into the grasp 5-vector.
CX, CY, THETA, OPENING, JAW = range(5)


def wrap_angle(theta):
    """Wrap angles (radians) to ``[-pi/2, pi/2)``; a grasp is the same after a half turn."""
    theta = np.asarray(theta, dtype=np.float64)
    return (theta + np.pi / 2) % np.pi - np.pi / 2


def angle_difference(a, b):
    """Smallest difference between grasp angles ``a`` and ``b`` (radians) modulo pi, in
    ``[0, pi/2]``."""
    d = np.abs(wrap_angle(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)))
    return np.minimum(d, np.pi - d)


def grasps_to_rectangles(grasps) -> np.ndarray:
    """Corners of grasp rectangles.

    Args:
        grasps: ``(..., 5)`` array of ``(cx, cy, theta, opening, jaw)`` (pixels, radians).

    Returns:
        ``(..., 4, 2)`` float64 corners in Cornell order: ``p0 -> p1`` a plate edge of length
        ``jaw``, ``p1 -> p2`` along the opening direction ``(cos theta, sin theta)``.
    """
    g = np.asarray(grasps, dtype=np.float64)
    centre = g[..., [CX, CY]]
    u = np.stack([np.cos(g[..., THETA]), np.sin(g[..., THETA])], axis=-1)  # opening direction
    v = np.stack([-u[..., 1], u[..., 0]], axis=-1)  # plate direction
    half_open = 0.5 * g[..., OPENING, None] * u
    half_jaw = 0.5 * g[..., JAW, None] * v
    p0 = centre - half_open - half_jaw
    p1 = centre - half_open + half_jaw
    p2 = centre + half_open + half_jaw
    p3 = centre + half_open - half_jaw
    return np.stack([p0, p1, p2, p3], axis=-2)


def rectangles_to_grasps(rectangles) -> np.ndarray:
    """Inverse of :func:`grasps_to_rectangles`.

    Annotated rectangles are rarely exact rectangles, so the opening vector is the mean of the two
    opening edges (``p1 -> p2`` and ``p0 -> p3``) and the jaw vector the mean of the two plate
    edges.

    Args:
        rectangles: ``(..., 4, 2)`` corners in Cornell order (pixels).

    Returns:
        ``(..., 5)`` float64 grasps ``(cx, cy, theta, opening, jaw)``, theta in ``[-pi/2, pi/2)``.
    """
    r = np.asarray(rectangles, dtype=np.float64)
    if r.shape[-2:] != (4, 2):
        raise ValueError(f"rectangles must have shape (..., 4, 2), got {r.shape}")
    centre = r.mean(axis=-2)
    opening_vec = 0.5 * ((r[..., 2, :] - r[..., 1, :]) + (r[..., 3, :] - r[..., 0, :]))
    jaw_vec = 0.5 * ((r[..., 1, :] - r[..., 0, :]) + (r[..., 2, :] - r[..., 3, :]))
    theta = wrap_angle(np.arctan2(opening_vec[..., 1], opening_vec[..., 0]))
    opening = np.linalg.norm(opening_vec, axis=-1)
    jaw = np.linalg.norm(jaw_vec, axis=-1)
    return np.stack([centre[..., 0], centre[..., 1], theta, opening, jaw], axis=-1)


# --------------------------------------------------------------------------- affine maps


def identity_matrix() -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def translation_matrix(dx: float, dy: float) -> np.ndarray:
    """Shift by ``(dx, dy)`` pixels."""
    return np.array([[1.0, 0.0, dx], [0.0, 1.0, dy]])


def scale_matrix(sx: float, sy: float | None = None) -> np.ndarray:
    """Resize an image by ``(sx, sy)`` with pixel-centre alignment (as ``cv2.resize``).

    With pixel centres at integer coordinates, the image edge sits at ``-0.5``; a resize keeps the
    edges in place, so ``x' = (x + 0.5) * sx - 0.5``.
    """
    sy = sx if sy is None else sy
    return np.array([[sx, 0.0, 0.5 * sx - 0.5], [0.0, sy, 0.5 * sy - 0.5]])


def rotation_matrix(angle: float, centre) -> np.ndarray:
    """Rotate by ``angle`` radians about ``centre = (x, y)``; positive turns clockwise on screen.

    A grasp's ``theta`` increases by ``angle`` under this map.
    """
    c, s = np.cos(angle), np.sin(angle)
    cx, cy = float(centre[0]), float(centre[1])
    return np.array([[c, -s, cx - c * cx + s * cy], [s, c, cy - s * cx - c * cy]])


def compose(*matrices) -> np.ndarray:
    """Compose affine maps: ``compose(A, B)`` applies ``B`` first, then ``A``."""
    out = identity_matrix()
    for m in reversed(matrices):
        m = np.asarray(m, dtype=np.float64)
        out = np.concatenate(
            [m[:, :2] @ out[:, :2], (m[:, :2] @ out[:, 2] + m[:, 2])[:, None]], axis=1
        )
    return out


def crop_resize_matrix(x0: float, y0: float, crop: float, size: int) -> np.ndarray:
    """Map taking a ``crop x crop`` window whose top-left pixel is ``(x0, y0)`` to a
    ``size x size`` image."""
    return compose(scale_matrix(size / crop), translation_matrix(-x0, -y0))


def apply_affine(points, matrix) -> np.ndarray:
    """Apply a ``(2, 3)`` affine map to ``(..., 2)`` points (pixels)."""
    p = np.asarray(points, dtype=np.float64)
    m = np.asarray(matrix, dtype=np.float64)
    return p @ m[:, :2].T + m[:, 2]


def transform_rectangles(rectangles, matrix) -> np.ndarray:
    """Move ``(..., 4, 2)`` rectangles with their image under an affine map (corner order kept)."""
    return apply_affine(rectangles, matrix)
