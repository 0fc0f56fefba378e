"""Grasp conventions: where an object's positive grasps go (across a part, along it, on a rim).

A grasp is ``(cx, cy, theta, opening, jaw)`` in the object's local frame: centre and opening in
pixels, ``theta`` the direction the gripper opens in (radians). The rules are called as
``rule(rng, values)`` with the recipe's drawn values, once the object's parts are drawn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .shapes import evaluate


def grasp(rng, x, y, theta, opening, jaw_ratio=(0.45, 0.6)) -> tuple:
    return (x, y, theta, opening, opening * rng.uniform(*jaw_ratio))


def opening(rng, width, margin=(1.15, 1.4), minimum=45.0) -> float:
    """Gripper opening (px) for an object part ``width`` px wide."""
    return max(minimum, width * rng.uniform(*margin) + rng.uniform(4, 10))


def positions(rng, lo, hi, n) -> np.ndarray:
    """``n`` sorted positions in ``[lo, hi)``."""
    return np.sort(rng.uniform(lo, hi, n))


def n_grasps(rng) -> int:
    return int(rng.integers(3, 7))


def n_rim_grasps(rng) -> int:
    # rims are grasped anywhere around: more positives, so the valid region is a near-continuous
    # ring
    return int(rng.integers(6, 9))


@dataclass(frozen=True)
class Across:
    """Across a part lying along local x, at positions in ``[lo, hi)`` along it."""

    lo: object
    hi: object
    width: object  # of the part (px): the opening fits it

    def __call__(self, rng, values) -> list[tuple]:
        lo, hi, width = (evaluate(x, values) for x in (self.lo, self.hi, self.width))
        return [
            grasp(
                rng, x, rng.normal(0, 1.5), math.pi / 2 + rng.normal(0, 0.06), opening(rng, width)
            )
            for x in positions(rng, lo, hi, n_grasps(rng))
        ]


@dataclass(frozen=True)
class Along:
    """End to end along local x (the opening spans ``length``), at offsets in ``[lo, hi)``."""

    lo: object
    hi: object
    length: object
    jitter: float = 1.5  # px, of the centre along x
    turn: float = 0.06  # rad, of the direction
    margin: tuple = (1.08, 1.18)

    def __call__(self, rng, values) -> list[tuple]:
        lo, hi, length = (evaluate(x, values) for x in (self.lo, self.hi, self.length))
        return [
            grasp(
                rng,
                rng.normal(0, self.jitter),
                y,
                rng.normal(0, self.turn),
                opening(rng, length, self.margin),
            )
            for y in positions(rng, lo, hi, n_grasps(rng))
        ]


@dataclass(frozen=True)
class Rim:
    """On a circular rim of ``radius``: the opening radial (across the wall), all around it."""

    radius: object
    opening_range: tuple = (42, 54)  # px, the opening is drawn uniformly from it

    def __call__(self, rng, values) -> list[tuple]:
        radius = evaluate(self.radius, values)
        lo, hi = (evaluate(x, values) for x in self.opening_range)
        n = n_rim_grasps(rng)
        start = rng.uniform(0, 2 * math.pi)
        alphas = start + np.arange(n) * 2 * math.pi / n + rng.normal(0, 0.15, n)
        return [
            grasp(rng, radius * math.cos(a), radius * math.sin(a), a, rng.uniform(lo, hi))
            for a in alphas
        ]


@dataclass(frozen=True)
class Through:
    """Through the centre of a round object, at any angle; centres jittered by ``jitter`` px."""

    diameter: object
    margin: tuple
    jitter: float | None = None

    def __call__(self, rng, values) -> list[tuple]:
        thetas = rng.uniform(-math.pi / 2, math.pi / 2, n_grasps(rng))
        diameter = evaluate(self.diameter, values)
        if self.jitter is None:
            return [grasp(rng, 0, 0, t, opening(rng, diameter, self.margin)) for t in thetas]
        return [
            grasp(
                rng,
                rng.normal(0, self.jitter),
                rng.normal(0, self.jitter),
                t,
                opening(rng, diameter, self.margin),
            )
            for t in thetas
        ]


@dataclass(frozen=True)
class AcrossBar:
    """Across a bar centred at ``(cx, cy)`` that runs along ``angle``, over its middle 70 %."""

    cx: object
    cy: object
    length: object
    half_width: object
    angle: float

    def __call__(self, rng, values) -> list[tuple]:
        cx, cy, length, hw = (
            evaluate(x, values) for x in (self.cx, self.cy, self.length, self.half_width)
        )
        ang = self.angle
        return [
            grasp(
                rng,
                cx + t * math.cos(ang),
                cy + t * math.sin(ang),
                ang + math.pi / 2 + rng.normal(0, 0.06),
                opening(rng, 2 * hw),
            )
            for t in positions(rng, -0.35 * length, 0.35 * length, n_grasps(rng))
        ]
