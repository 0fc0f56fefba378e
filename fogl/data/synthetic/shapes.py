"""The shape language: parts, object models, recipes in terms of drawn values, and transforms.

An object is a list of parts (rectangles, ellipses, rings, polygons) in its own frame: x along its
main axis, in image pixels, heights in metres above the table. A :class:`Recipe` lists an object's
random values in the order they are drawn and states its parts in terms of them (``0.4 * v.L``, a
part at 0.4 object lengths), so that the numbers of one category sit in one table. Every value is
computed with the same operations, in the same order, as the expression reads.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# ----------------------------------------------------------------------------- values


class Value:
    """A number or colour that a recipe states in terms of its drawn values (see :data:`v`).

    Arithmetic on values builds an expression, evaluated later by :func:`evaluate`, operand by
    operand from left to right, exactly as Python would evaluate the same expression on numbers.
    """

    def at(self, values: dict, rng: np.random.Generator | None):
        raise NotImplementedError

    def __add__(self, other):
        return _Op(operator.add, self, other)

    def __radd__(self, other):
        return _Op(operator.add, other, self)

    def __sub__(self, other):
        return _Op(operator.sub, self, other)

    def __rsub__(self, other):
        return _Op(operator.sub, other, self)

    def __mul__(self, other):
        return _Op(operator.mul, self, other)

    def __rmul__(self, other):
        return _Op(operator.mul, other, self)

    def __truediv__(self, other):
        return _Op(operator.truediv, self, other)

    def __rtruediv__(self, other):
        return _Op(operator.truediv, other, self)

    def __pow__(self, other):
        return _Op(operator.pow, self, other)

    def __neg__(self):
        return _Op(operator.neg, self)


def evaluate(x, values: dict, rng: np.random.Generator | None = None):
    """The number (or colour) ``x`` stands for; plain numbers and tuples are themselves.

    ``rng`` is only given while a recipe's values are drawn: a random value anywhere else (in a
    part, say) would draw out of order, so it raises instead.
    """
    return x.at(values, rng) if isinstance(x, Value) else x


class _Op(Value):
    def __init__(self, fn: Callable, *args):
        self.fn, self.args = fn, args

    def at(self, values, rng):
        return self.fn(*(evaluate(a, values, rng) for a in self.args))


class _Name(Value):
    def __init__(self, name: str):
        self.name = name

    def at(self, values, rng):
        return values[self.name]


class _Names:
    def __getattr__(self, name: str) -> _Name:
        if name.startswith("_"):
            raise AttributeError(name)
        return _Name(name)


# ``v.L`` stands for the value a recipe drew as ``L``; ``v.base`` is the instance's base colour.
v = _Names()


class _Draw(Value):
    def __init__(self, fn: Callable, *args):
        self.fn, self.args = fn, args

    def at(self, values, rng):
        if rng is None:
            raise TypeError("a random value outside a recipe's draws")
        # the arguments first (they may draw too: the colour family of a palette), then the value
        return self.fn(rng, *(evaluate(a, values, rng) for a in self.args))


def vary_colour(rng: np.random.Generator, base, spread: float = 30) -> tuple:
    """An RGB colour (ints) around ``base``, kept off pure black and white."""
    c = np.clip(np.array(base, dtype=float) + rng.normal(0, spread, 3), 20, 245)
    return tuple(int(x) for x in c)


def choose(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


def _either(rng, p, a, b):
    return a if rng.random() < p else b


def _shade(colour, factor) -> tuple:
    return tuple(int(x * factor) for x in colour)


def uniform(lo, hi) -> Value:
    """A number drawn uniformly from ``[lo, hi)``."""
    return _Draw(lambda rng, lo, hi: rng.uniform(lo, hi), lo, hi)


def pick(options) -> Value:
    """One of ``options``, drawn with equal odds."""
    return _Draw(choose, options)


def either(p: float, a, b) -> Value:
    """``a`` with probability ``p``, else ``b`` (both fixed values)."""
    return _Draw(_either, p, a, b)


def palette(base, spread: float = 30) -> Value:
    """A colour drawn around ``base`` (itself a colour or a drawn one, e.g. ``pick(BRIGHT)``)."""
    return _Draw(vary_colour, base, spread)


def shade(colour, factor: float) -> Value:
    """``colour`` darkened by ``factor`` (nothing drawn)."""
    return _Op(_shade, colour, factor)


def draw(table: dict, rng: np.random.Generator, values: dict) -> dict:
    """Draw ``table``'s values in its order into ``values`` (an entry may use earlier ones)."""
    for name, value in table.items():
        values[name] = evaluate(value, values, rng)
    return values


# ----------------------------------------------------------------------------- object model


@dataclass
class Part:
    """One primitive of an object, in the object's local frame (x = main axis, pixels).

    ``kind``: ``rect`` (half sizes ``a`` along x, ``b`` along y), ``ellipse`` (semi-axes a, b),
    ``ring`` (outer radius a, inner radius b) or ``poly`` (vertices ``points``).
    ``profile``: ``flat`` (constant height), ``round`` (a cylinder lying along local x) or
    ``dome`` (an ellipsoid cap). In a recipe, the numbers and the colour may be values (``v.L``).
    """

    kind: str
    cx: float
    cy: float
    a: float
    b: float
    colour: tuple
    height: float
    profile: str = "flat"
    angle: float = 0.0
    points: np.ndarray | None = None

    def at(self, values: dict) -> Part:
        """This part with the recipe's drawn ``values`` put in."""
        points = None
        if self.points is not None:
            points = np.array([[evaluate(x, values) for x in p] for p in self.points])
        fields = (self.cx, self.cy, self.a, self.b, self.colour, self.height)
        cx, cy, a, b, colour, height = (evaluate(x, values) for x in fields)
        angle = evaluate(self.angle, values)
        return Part(self.kind, cx, cy, a, b, colour, height, self.profile, angle, points)


def rect(cx, cy, a, b, colour, height, profile="flat", angle=0.0) -> Part:
    return Part("rect", cx, cy, a, b, colour, height, profile, angle)


def ellipse(cx, cy, a, b, colour, height, profile="flat") -> Part:
    return Part("ellipse", cx, cy, a, b, colour, height, profile)


def ring(cx, cy, outer, inner, colour, height) -> Part:
    return Part("ring", cx, cy, outer, inner, colour, height)


def poly(points, colour, height, profile="flat") -> Part:
    """A polygon; ``points`` are ``(x, y)`` vertices."""
    return Part("poly", 0, 0, 0, 0, colour, height, profile, points=points)


@dataclass
class ObjectModel:
    parts: list[Part]
    # positive grasps in the local frame: (cx, cy, theta, opening, jaw)
    grasps: list[tuple] = field(default_factory=list)
    # whether the object looks the same after a half turn (affects nothing but pose sampling)
    symmetric: bool = False


@dataclass(frozen=True)
class Recipe:
    """One kind of object: its random values, its parts in terms of them, where its grasps go.

    ``draws``: name -> value, drawn in this order (a value may use earlier ones, and the
    instance's base colour ``v.base``). ``grasps``:
    ``(rng, values) -> [(cx, cy, theta, opening, jaw)]``, drawn after the parts.
    """

    draws: dict
    parts: list[Part]
    grasps: Callable[[np.random.Generator, dict], list[tuple]]
    symmetric: bool = False

    def draw(self, rng: np.random.Generator, values: dict) -> dict:
        return draw(self.draws, rng, values)

    def assemble(self, rng: np.random.Generator, values: dict, extra_parts=()) -> ObjectModel:
        """The object for drawn ``values``; ``extra_parts`` lie on top of the recipe's own."""
        parts = [part.at(values) for part in [*self.parts, *extra_parts]]
        return ObjectModel(parts, self.grasps(rng, values), self.symmetric)

    def build(self, rng: np.random.Generator, style: dict) -> ObjectModel:
        return self.assemble(rng, self.draw(rng, start_values(style)))


def start_values(style: dict) -> dict:
    """What a recipe's draws start from: the instance's base colour, as ``v.base``."""
    return {"base": style["colour"]}


# ----------------------------------------------------------------------------- transforms


def rotation(angle: float) -> np.ndarray:
    """``(2, 2)`` matrix that turns row vectors by ``angle`` (radians, clockwise on screen)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, s], [-s, c]])


def part_polygon(part: Part) -> np.ndarray:
    """Outline of a part in the local frame, ``(K, 2)`` (rings: the outer circle)."""
    if part.kind == "poly":
        pts = np.asarray(part.points, dtype=float)
    elif part.kind == "rect":
        pts = np.array([[-part.a, -part.b], [part.a, -part.b], [part.a, part.b], [-part.a, part.b]])
    else:
        t = np.linspace(0, 2 * np.pi, 48, endpoint=False)
        b = part.a if part.kind == "ring" else part.b
        pts = np.stack([part.a * np.cos(t), b * np.sin(t)], axis=1)
    return pts @ rotation(part.angle) + [part.cx, part.cy]


def to_image(points: np.ndarray, pose: tuple) -> np.ndarray:
    """Local-frame ``(K, 2)`` points into image pixels for ``pose = (x, y, phi)``."""
    x, y, phi = pose
    return points @ rotation(phi) + [x, y]
