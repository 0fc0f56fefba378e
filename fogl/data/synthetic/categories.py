"""The 22 Table I categories as object recipes: geometry, colours, heights and grasp convention.

Each category is one table (a :class:`~.shapes.Recipe`): sizes in pixels (``L`` length, ``W``
width, ``hw`` half width, ``R`` radius), heights in metres, parts in terms of them. The few
categories with a choice to make (a head shape, a handle, a long fruit, a letter shape) add a
short builder. :data:`CATEGORIES` maps each category key to its builder and base colour.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from .grasps import Across, AcrossBar, Along, Rim, Through, grasp, n_grasps, opening
from .shapes import (
    ObjectModel,
    Recipe,
    choose,
    draw,
    either,
    ellipse,
    palette,
    pick,
    poly,
    rect,
    ring,
    shade,
    start_values,
    uniform,
    v,
)

# Colour families (RGB)
BRIGHT = [
    (220, 40, 40),
    (40, 90, 210),
    (40, 170, 70),
    (240, 200, 30),
    (230, 120, 20),
    (150, 50, 170),
    (20, 170, 190),
]
DARK = [(30, 30, 35), (60, 60, 70), (90, 90, 100), (150, 150, 160), (40, 40, 60)]
METAL = [(170, 170, 175), (190, 185, 170), (150, 155, 160)]
FRUIT_COLOURS = [
    (210, 30, 30),
    (240, 200, 40),
    (240, 140, 30),
    (90, 170, 40),
    (120, 40, 110),
    (200, 170, 110),
]
WHITE = (245, 245, 245)


BOTTLE = Recipe(
    draws=dict(
        L=uniform(150, 205),
        W=uniform(50, 70),
        body=palette(v.base),
        label=palette(pick(BRIGHT)),
        cap=palette(pick(DARK)),
        h=uniform(0.05, 0.08),
    ),
    parts=[
        rect(-0.1 * v.L, 0, 0.4 * v.L, v.W / 2, v.body, v.h, "round"),
        rect(-0.12 * v.L, 0, 0.18 * v.L, v.W / 2, v.label, v.h, "round"),
        ellipse(0.3 * v.L, 0, 0.1 * v.L, 0.45 * v.W, v.body, v.h * 0.95, "dome"),  # shoulder
        rect(0.41 * v.L, 0, 0.08 * v.L, 0.2 * v.W, v.body, v.h * 0.75, "round"),  # neck
        rect(0.49 * v.L, 0, 0.035 * v.L, 0.26 * v.W, v.cap, v.h * 0.78, "round"),
    ],
    # by the neck, below the cap
    grasps=Across(0.34 * v.L, 0.47 * v.L, width=0.4 * v.W),
)

BOX = Recipe(
    draws=dict(
        L=uniform(95, 135),
        W=uniform(70, 95),
        c=palette(v.base),
        h=uniform(0.04, 0.08),
        label_x=uniform(-0.1, 0.1),
        label=palette(pick(BRIGHT)),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.W / 2, v.c, v.h),
        rect(v.label_x * v.L, 0, 0.25 * v.L, 0.3 * v.W, v.label, v.h),
    ],
    # end to end along its length, the jaws on its two end faces
    grasps=Along(-0.3 * v.W, 0.3 * v.W, length=v.L),
    symmetric=True,
)

COOKING = Recipe(
    draws=dict(
        L=uniform(185, 220),
        hw=uniform(7, 10),
        handle=palette(v.base),
        head=palette(pick(METAL + DARK)),
        h=uniform(0.015, 0.025),
    ),
    parts=[rect(-0.18 * v.L, 0, 0.32 * v.L, v.hw, v.handle, v.h, "round")],
    grasps=Across(-0.42 * v.L, -0.05 * v.L, width=2 * v.hw),
)
# A utensil's head, with even odds: round (a ladle, a pan) or flat (a spatula); b = half width.
COOKING_HEADS = (
    (
        dict(head_b=uniform(20, 27)),
        ellipse(0.32 * v.L, 0, 0.17 * v.L, v.head_b, v.head, v.h * 1.2, "dome"),
    ),
    (
        dict(head_b=uniform(24, 32)),
        rect(0.3 * v.L, 0, 0.16 * v.L, v.head_b, v.head, v.h * 0.8),
    ),
)


def build_cooking(rng, style) -> ObjectModel:
    values = COOKING.draw(rng, start_values(style))
    head_draws, head = COOKING_HEADS[0] if rng.random() < 0.5 else COOKING_HEADS[1]
    return COOKING.assemble(rng, draw(head_draws, rng, values), [head])


CUP = Recipe(
    draws=dict(
        R=uniform(42, 58),
        t=uniform(6, 10),  # wall thickness
        c=palette(v.base),
        inside=shade(v.c, 0.55),
        h=uniform(0.06, 0.09),
    ),
    parts=[
        ellipse(0, 0, v.R - v.t, v.R - v.t, v.inside, v.h * 0.25),
        ring(0, 0, v.R, v.R - v.t, v.c, v.h),
    ],
    # on the rim, one jaw inside (the handle is no grasp)
    grasps=Rim(v.R - v.t / 2),
)
CUP_HANDLE = ring(v.R + 9, 0, 15, 8, v.c, v.h * 0.8)
CUP_HANDLE_ODDS = 0.3  # of a cup or bowl other than a mug (mugs always have one)


def build_cup(rng, style) -> ObjectModel:
    values = CUP.draw(rng, start_values(style))
    handle = style["name"] == "Mug" or rng.random() < CUP_HANDLE_ODDS
    return CUP.assemble(rng, values, [CUP_HANDLE] if handle else [])


def fruit_grasps(rng, values) -> list[tuple]:
    """Through the centre at any angle, the opening fitted to the fruit's extent that way; a
    direction more than 150 px long turns across the fruit instead."""
    a, b = values["a"], values["b"]
    grasps = []
    for theta in rng.uniform(-math.pi / 2, math.pi / 2, n_grasps(rng)):
        extent = 2.0 / math.sqrt((math.cos(theta) / a) ** 2 + (math.sin(theta) / b) ** 2)
        if extent > 150:
            theta, extent = math.pi / 2 + rng.normal(0, 0.1), 2 * b
        x, y = rng.normal(0, 3), rng.normal(0, 2)
        grasps.append(grasp(rng, x, y, theta, opening(rng, extent, (1.1, 1.25))))
    return grasps


# Semi-axes (px) of a round fruit, and of a long one (drawn after a round fruit's, replacing them).
FRUIT_SIZE = dict(a=uniform(32, 48), b=v.a * uniform(0.78, 1.0))
LONG_FRUIT_SIZE = dict(a=uniform(70, 90), b=uniform(22, 28))
LONG_FRUITS = ("Banana", "Ear_of_Corn", "Squash")
FRUIT = Recipe(
    # thinner fruit are lower
    draws=dict(c=palette(v.base, 25), h=uniform(0.05, 0.08) * (v.b / 40) ** 0.5),
    parts=[
        ellipse(0, 0, v.a, v.b, v.c, v.h, "dome"),
        rect(v.a * 0.92, 0, 5, 2.5, (90, 60, 30), v.h * 0.8),  # stalk
    ],
    grasps=fruit_grasps,
    symmetric=True,
)


def build_fruit(rng, style) -> ObjectModel:
    values = draw(FRUIT_SIZE, rng, start_values(style))
    if style["name"] in LONG_FRUITS:
        draw(LONG_FRUIT_SIZE, rng, values)
    return FRUIT.assemble(rng, FRUIT.draw(rng, values))


SHAVER = Recipe(
    draws=dict(
        L=uniform(110, 140),  # of the handle
        hw=uniform(10, 13),
        c=palette(v.base),
        head=palette(pick(DARK)),
        h=uniform(0.02, 0.03),
        head_b=uniform(27, 34),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.hw, v.c, v.h, "round"),
        rect(v.L / 2 + 8, 0, 9, v.head_b, v.head, v.h * 1.4),
    ],
    grasps=Across(-0.35 * v.L, 0.2 * v.L, width=2 * v.hw),
)

SNACK = Recipe(
    draws=dict(
        L=uniform(90, 120),
        W=uniform(40, 55),
        c=palette(v.base),
        h=uniform(0.015, 0.025),
        crimp=shade(v.c, 0.7),
        stripe=palette(WHITE, 10),
    ),
    parts=[
        rect(0, 0, v.L / 2 - 8, v.W / 2, v.c, v.h, "round"),
        rect(0, 0, v.L / 2 - 8, v.W / 8, v.stripe, v.h, "round"),
        rect(-v.L / 2 + 4, 0, 5, v.W / 2 + 2, v.crimp, v.h * 0.3),
        rect(v.L / 2 - 4, 0, 5, v.W / 2 + 2, v.crimp, v.h * 0.3),
    ],
    # across the bag, the jaws on its two long sides
    grasps=Across(-0.3 * v.L, 0.3 * v.L, width=v.W),
    symmetric=True,
)

SPONGE = Recipe(
    draws=dict(
        L=uniform(90, 115),
        W=uniform(60, 75),
        top=palette((235, 210, 60), 20),
        pad=palette((40, 140, 60), 20),
        h=uniform(0.035, 0.045),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.W / 2, v.top, v.h),
        rect(-0.3 * v.L, 0, 0.2 * v.L, v.W / 2, v.pad, v.h * 1.05),
    ],
    # squeezed lengthwise: the opening spans the sponge's length
    grasps=Along(-0.3 * v.W, 0.3 * v.W, length=v.L, jitter=2, turn=0.05, margin=(1.1, 1.2)),
    symmetric=True,
)

TOOTHBRUSH = Recipe(
    draws=dict(
        L=uniform(170, 200),
        hw=uniform(6, 8),
        c=palette(v.base),
        h=uniform(0.015, 0.02),
        bristles=palette((240, 240, 245), 10),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.hw, v.c, v.h, "round"),
        rect(0.4 * v.L, 0, 0.09 * v.L, v.hw + 2, v.bristles, v.h * 1.6),
    ],
    # at the handle end
    grasps=Across(-0.45 * v.L, -0.2 * v.L, width=2 * v.hw),
)

TOOTHPASTE = Recipe(
    draws=dict(
        L=uniform(140, 175),
        W=uniform(38, 50),
        c=palette(v.base),
        h=uniform(0.025, 0.035),
        label=palette(WHITE, 10),
        cap=palette(pick(BRIGHT + DARK)),
    ),
    parts=[
        # the tube narrows from the crimped end to the cap
        poly(
            [
                [-0.5 * v.L, -0.58 * v.W],
                [-0.5 * v.L, 0.58 * v.W],
                [0.4 * v.L, 0.36 * v.W],
                [0.4 * v.L, -0.36 * v.W],
            ],
            v.c,
            v.h,
            "round",
        ),
        rect(-0.1 * v.L, 0, 0.15 * v.L, 0.3 * v.W, v.label, v.h, "round"),
        rect(0.46 * v.L, 0, 0.06 * v.L, 0.3 * v.W, v.cap, v.h * 1.1, "round"),
    ],
    # at the flat crimped end, away from the cap
    grasps=Across(-0.48 * v.L, -0.3 * v.L, width=1.1 * v.W),
)

CAN = Recipe(
    draws=dict(R=uniform(30, 35), c=palette(v.base), h=uniform(0.11, 0.125), lid=pick(METAL)),
    parts=[
        ellipse(0, 0, v.R, v.R, v.c, v.h),
        ring(0, 0, v.R - 2, v.R - 6, v.lid, v.h * 1.02),
        ellipse(v.R * 0.35, 0, 5, 3, (120, 120, 125), v.h * 1.02),  # ring pull
    ],
    grasps=Through(2 * v.R, margin=(1.15, 1.3), jitter=1.5),
    symmetric=True,
)


def visor_grasps(rng, values) -> list[tuple]:
    """Pinching the visor, the jaws closing across it, anywhere along its front."""
    R = values["R"]
    return [
        grasp(
            rng, R + rng.uniform(12, 28), y, math.pi / 2 + rng.normal(0, 0.08), rng.uniform(46, 56)
        )
        for y in rng.uniform(-0.3 * R, 0.3 * R, n_grasps(rng))
    ]


CAP = Recipe(
    draws=dict(R=uniform(58, 72), c=palette(v.base), h=uniform(0.07, 0.09)),
    parts=[
        poly(
            [
                [v.R * 0.55, -0.75 * v.R],
                [v.R + 40, -0.45 * v.R],
                [v.R + 48, 0],
                [v.R + 40, 0.45 * v.R],
                [v.R * 0.55, 0.75 * v.R],
            ],
            shade(v.c, 0.8),
            0.012,
        ),
        ellipse(0, 0, v.R, v.R, v.c, v.h, "dome"),
    ],
    # by the visor
    grasps=visor_grasps,
)
# A straw hat: a crown on a wide brim, grasped on the brim all around.
STRAW_HAT = replace(
    CAP,
    parts=[
        ellipse(0, 0, v.R + 28, v.R + 28, shade(v.c, 0.9), 0.012),
        ellipse(0, 0, v.R * 0.75, v.R * 0.75, v.c, v.h, "dome"),
    ],
    grasps=Rim(v.R + 16, opening_range=(44, 52)),
)

ELECTRONICS = Recipe(
    draws=dict(
        L=uniform(95, 135),
        W=uniform(50, 70),
        body=palette(pick(DARK), 15),
        h=uniform(0.015, 0.03),
        screen=palette((40, 60, 90), 15),
        button=palette((200, 200, 205), 15),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.W / 2, v.body, v.h),
        rect(-0.12 * v.L, 0, 0.3 * v.L, 0.38 * v.W, v.screen, v.h * 1.02),
        ellipse(0.33 * v.L, 0, 0.07 * v.L, 0.07 * v.L, v.button, v.h * 1.04),
    ],
    # across its width, as a hand holds a phone or a remote
    grasps=Across(-0.3 * v.L, 0.3 * v.L, width=v.W),
)


def bridge_grasps(rng, values) -> list[tuple]:
    """Pinching the bridge between the lenses."""
    R = values["R"]
    return [
        grasp(
            rng,
            rng.normal(0, 2),
            -R * 0.2 + rng.normal(0, 1.5),
            math.pi / 2 + rng.normal(0, 0.08),
            rng.uniform(45, 54),
        )
        for _ in range(n_grasps(rng))
    ]


GLASSES = Recipe(
    draws=dict(
        R=uniform(22, 28),  # of a lens
        frame=palette(pick(DARK), 20),
        lens=palette((120, 130, 140), 15),
        h=uniform(0.02, 0.035),
    ),
    parts=[
        part
        for side in (-1, 1)  # left and right: lens, rim, temple
        for part in (
            ellipse(side * (v.R + 6), 0, v.R, v.R * 0.85, v.lens, v.h * 0.8, "dome"),
            ring(side * (v.R + 6), 0, v.R + 3, v.R, v.frame, v.h),
            rect(side * (v.R + 6), -v.R * 0.25, v.R * 1.1, 2.5, v.frame, v.h * 1.1),
        )
    ]
    + [rect(0, -v.R * 0.2, 7, 3.5, v.frame, v.h)],  # bridge
    # at the bridge
    grasps=bridge_grasps,
)
GOGGLES = replace(GLASSES, draws={**GLASSES.draws, "lens": palette((60, 110, 150), 15)})

SCISSORS = Recipe(
    draws=dict(
        L=uniform(150, 185), handle=palette(v.base), blade=pick(METAL), h=uniform(0.012, 0.018)
    ),
    parts=[
        poly(
            [[-0.15 * v.L, -8], [0.5 * v.L, -1.5], [0.5 * v.L, 1.5], [-0.15 * v.L, 8]], v.blade, v.h
        ),
        ring(-0.33 * v.L, -15, 18, 10, v.handle, v.h * 1.3),
        ring(-0.33 * v.L, 15, 18, 10, v.handle, v.h * 1.3),
        ellipse(-0.12 * v.L, 0, 4, 4, (80, 80, 85), v.h * 1.5),  # pivot
    ],
    # across the closed blades
    grasps=Across(0.0, 0.25 * v.L, width=14),
)

LOCK = Recipe(
    draws=dict(
        hl=uniform(22, 28),  # half length of the body
        hw=uniform(18, 22),
        body=palette(either(0.6, (200, 170, 60), (160, 160, 165)), 15),  # brass or steel
        h=uniform(0.025, 0.035),
        shackle=pick(METAL),
    ),
    parts=[
        ring(-v.hl - 2, 0, 0.85 * v.hw, 0.85 * v.hw - 6, v.shackle, v.h * 0.6),
        rect(0, 0, v.hl, v.hw, v.body, v.h),
        ellipse(v.hl * 0.3, 0, 3, 3, (60, 60, 60), v.h * 1.01),  # keyhole
    ],
    # squeezed from the shackle side to the bottom, along the body
    grasps=Along(-0.4 * v.hw, 0.4 * v.hw, length=2 * v.hl),
)

PEN = Recipe(
    draws=dict(
        L=uniform(130, 160),
        hw=uniform(4.5, 6.5),
        c=palette(v.base),
        h=uniform(0.01, 0.015),
        barrel=palette((235, 235, 235), 15),
    ),
    parts=[
        rect(0, 0, v.L / 2, v.hw, v.barrel, v.h, "round"),
        rect(0.36 * v.L, 0, 0.14 * v.L, v.hw + 1, v.c, v.h * 1.1, "round"),  # cap
        rect(0.33 * v.L, v.hw + 1.5, 0.09 * v.L, 1.5, v.c, v.h * 1.2),  # clip
    ],
    grasps=Across(-0.3 * v.L, 0.2 * v.L, width=2 * v.hw),
)

SOLE = [
    [-0.5 * v.L, -0.32 * v.W],
    [-0.38 * v.L, -0.45 * v.W],
    [0.2 * v.L, -0.5 * v.W],
    [0.45 * v.L, -0.38 * v.W],
    [0.5 * v.L, 0],
    [0.45 * v.L, 0.38 * v.W],
    [0.2 * v.L, 0.5 * v.W],
    [-0.38 * v.L, 0.45 * v.W],
    [-0.5 * v.L, 0.32 * v.W],
]
SHOE_SIZE = dict(L=uniform(200, 228), W=uniform(72, 88), c=palette(v.base))
SHOE = Recipe(
    draws=dict(**SHOE_SIZE, sole=palette((230, 230, 225), 10), upper_h=uniform(0.08, 0.1)),
    parts=[
        poly(SOLE, v.sole, 0.03),
        ellipse(-0.02 * v.L, 0, 0.44 * v.L, 0.42 * v.W, v.c, v.upper_h, "dome"),
        ellipse(-0.28 * v.L, 0, 0.13 * v.L, 0.25 * v.W, shade(v.c, 0.35), 0.05),  # opening
    ],
    # across the heel
    grasps=Across(-0.44 * v.L, -0.22 * v.L, width=0.85 * v.W),
)
FLIP_FLOP = replace(
    SHOE,
    draws=dict(**SHOE_SIZE, strap_l=palette(pick(BRIGHT)), strap_r=palette(pick(BRIGHT))),
    parts=[
        poly(SOLE, v.c, 0.02),
        rect(0.1 * v.L, -0.2 * v.W, 0.18 * v.L, 3, v.strap_l, 0.03, angle=0.5),
        rect(0.1 * v.L, 0.2 * v.W, 0.18 * v.L, 3, v.strap_r, 0.03, angle=-0.5),
    ],
)

TAPE = Recipe(
    draws=dict(
        R=uniform(40, 52),
        r=v.R * uniform(0.55, 0.65),  # inner radius
        c=palette(v.base),
        h=uniform(0.03, 0.05),
    ),
    parts=[ring(0, 0, v.R, v.r, v.c, v.h), ring(0, 0, v.r + 3, v.r, shade(v.c, 0.6), v.h * 1.01)],
    # on the wall, one jaw inside the roll
    grasps=Rim((v.R + v.r) / 2, opening_range=(v.R - v.r + 22, v.R - v.r + 32)),
    symmetric=True,
)

# Every tool draws a shaft half width; a screwdriver's is fixed instead, a squeegee has none.
TOOL_SIZE = dict(
    L=uniform(160, 210),
    hw=uniform(12, 16),
    handle=palette(v.base),
    h=uniform(0.025, 0.035),
    shaft_hw=uniform(5, 9),
)
TOOL_HANDLE = rect(-0.28 * v.L, 0, 0.22 * v.L, v.hw, v.handle, v.h, "round")
TOOL = Recipe(
    draws=dict(**TOOL_SIZE, metal=pick(METAL)),
    parts=[TOOL_HANDLE, rect(0.19 * v.L, 0, 0.26 * v.L, v.shaft_hw, v.metal, v.h * 0.5, "round")],
    # at the handle
    grasps=Across(-0.42 * v.L, -0.12 * v.L, width=2 * v.hw),
)
SCREWDRIVER = replace(
    TOOL,
    parts=[TOOL_HANDLE, rect(0.19 * v.L, 0, 0.26 * v.L, 3.5, v.metal, v.h * 0.5, "round")],
)
SQUEEGEE = replace(
    TOOL,
    draws=dict(**TOOL_SIZE, blade_b=uniform(45, 55), blade=pick(DARK), metal=pick(METAL)),
    parts=[
        TOOL_HANDLE,
        rect(0.2 * v.L, 0, 8, v.blade_b, v.blade, v.h * 0.9),
        rect(0.0, 0, 0.2 * v.L, 5, v.metal, v.h * 0.7, "round"),
    ],
)


def by_name(
    default: Recipe, **variants: Recipe
) -> Callable[[np.random.Generator, dict], ObjectModel]:
    """A builder that takes the recipe named after the object (a straw hat among caps)."""
    return lambda rng, style: variants.get(style["name"], default).build(rng, style)


# "Others" (categories the robots never see): bars joined into an I, L, T, V or X, or a disc.
OTHERS_LOOK = dict(c=palette(pick(BRIGHT + DARK + METAL)), h=uniform(0.02, 0.06))
BAR_SIZES = dict(L0=uniform(110, 170), hw0=uniform(9, 20), L1=uniform(90, 150), hw1=uniform(9, 20))


def bars(*segments: tuple) -> Recipe:
    """Bars ``(centre x, centre y, length, half width, angle)``; grasps go across the first one."""
    return Recipe(
        draws=BAR_SIZES,
        parts=[
            rect(cx, cy, length / 2, hw, v.c, v.h, "round", angle=ang)
            for cx, cy, length, hw, ang in segments
        ],
        grasps=AcrossBar(*segments[0]),
    )


FIRST_BAR = (0.0, 0.0, v.L0, v.hw0, 0.0)
# Drawn with equal odds, in this order.
OTHER_SHAPES = {
    "I": bars(FIRST_BAR),
    "L": bars(FIRST_BAR, (-v.L0 / 2 + v.hw1, v.L1 / 2, v.L1, v.hw1, math.pi / 2)),
    "T": bars(FIRST_BAR, (0.0, v.L1 / 2, v.L1, v.hw1, math.pi / 2)),
    "V": bars(
        *[(0.5 * v.L0 * math.cos(a), 0.5 * v.L0 * math.sin(a), v.L0, v.hw0, a) for a in (0.4, -0.4)]
    ),
    "X": bars(FIRST_BAR, (0.0, 0.0, v.L1, v.hw1, math.pi / 2)),
    "disc": Recipe(
        draws=dict(R=uniform(35, 55), dot=palette(pick(BRIGHT))),
        parts=[
            ellipse(0, 0, v.R, v.R, v.c, v.h, "dome"),
            ellipse(0, 0, v.R * 0.4, v.R * 0.4, v.dot, v.h * 1.02),
        ],
        grasps=Through(2 * v.R, margin=(1.1, 1.2)),
        symmetric=True,
    ),
}


def build_others(rng, style) -> ObjectModel:
    values = draw(OTHERS_LOOK, rng, start_values(style))
    shape = OTHER_SHAPES[choose(rng, list(OTHER_SHAPES))]
    return shape.assemble(rng, shape.draw(rng, values))


class Category(NamedTuple):
    build: Callable[[np.random.Generator, dict], ObjectModel]
    # base colour (RGB) that instances vary around, or a list of them to pick one from
    colour: tuple | list
    # whether some instances (BRIGHT_ODDS of them) take a bright colour instead
    recolour: bool = True


BRIGHT_ODDS = 0.35
GREY = (150, 150, 150)

# Table I's 22 categories, in its order.
CATEGORIES = {
    "bottle": Category(BOTTLE.build, (60, 140, 200)),
    "box": Category(BOX.build, (180, 140, 90)),
    "cooking": Category(build_cooking, (40, 40, 40)),
    "cup&bowl": Category(build_cup, (200, 60, 60)),
    "fruits": Category(build_fruit, FRUIT_COLOURS),
    "shaver": Category(SHAVER.build, (40, 80, 180)),
    "snack": Category(SNACK.build, (200, 40, 120)),
    "sponge": Category(SPONGE.build, (235, 210, 60), recolour=False),
    "toothbrush": Category(TOOTHBRUSH.build, (60, 170, 200)),
    "toothpaste": Category(TOOTHPASTE.build, (230, 230, 240), recolour=False),
    "can": Category(CAN.build, (200, 30, 30)),
    "home_others": Category(build_others, GREY),
    "cap": Category(by_name(CAP, Straw_Hat=STRAW_HAT), (30, 60, 140)),
    "electronics": Category(ELECTRONICS.build, (40, 40, 45), recolour=False),
    "glasses": Category(by_name(GLASSES, Goggles=GOGGLES), (30, 30, 30), recolour=False),
    "scissors": Category(SCISSORS.build, (230, 100, 30)),
    "lock": Category(LOCK.build, (200, 170, 60)),
    "pen": Category(PEN.build, (30, 60, 200)),
    "shoes": Category(by_name(SHOE, Flip_Flop=FLIP_FLOP), (120, 70, 40)),
    "tape": Category(TAPE.build, (150, 150, 200)),
    "tools": Category(by_name(TOOL, Screwdriver=SCREWDRIVER, Squeegee=SQUEEGEE), (220, 180, 30)),
    "office_others": Category(build_others, GREY),
}


def build_instance(category: str, name: str, rng: np.random.Generator) -> ObjectModel:
    """One instance of ``category`` (object ``name``, e.g. ``Mug``): its colour, then its shape."""
    entry = CATEGORIES[category]
    if isinstance(entry.colour, list):
        base = choose(rng, entry.colour)
    elif entry.recolour and rng.random() < BRIGHT_ODDS:
        base = choose(rng, BRIGHT)
    else:
        base = entry.colour
    return entry.build(rng, {"name": name, "colour": base})
