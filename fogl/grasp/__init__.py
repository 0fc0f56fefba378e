"""Grasp geometry, GR-ConvNet map encoding/decoding and the Cornell rectangle metric.

Public, stable API:

- ``rectangle_iou(a, b) -> float``: exact IoU of two ``(4, 2)`` rectangles of ``(x, y)`` pixel
corners.
- ``grasp_correct(pred, gts) -> bool``: angle difference < 30 deg (mod 180) and IoU > 0.25 with some
  positive ground-truth rectangle.

Rectangles are in Cornell file order: the first two corners are a gripper-plate edge.
"""

from .maps import decode_grasp_maps, encode_grasp_maps, gaussian_filter
from .metric import correct_flags, grasp_accuracy, grasp_correct, rectangle_iou
from .rectangles import (
    angle_difference,
    apply_affine,
    compose,
    crop_resize_matrix,
    grasps_to_rectangles,
    rectangles_to_grasps,
    rotation_matrix,
    scale_matrix,
    transform_rectangles,
    translation_matrix,
    wrap_angle,
)

__all__ = [
    "angle_difference",
    "apply_affine",
    "compose",
    "correct_flags",
    "crop_resize_matrix",
    "decode_grasp_maps",
    "encode_grasp_maps",
    "gaussian_filter",
    "grasp_accuracy",
    "grasp_correct",
    "grasps_to_rectangles",
    "rectangle_iou",
    "rectangles_to_grasps",
    "rotation_matrix",
    "scale_matrix",
    "transform_rectangles",
    "translation_matrix",
    "wrap_angle",
]
