"""Recategorisation of Cornell object names into the paper's Table I categories.

Table I splits the 885 images of the extended Cornell dataset into two large categories (home,
office) and 22 small ones. The 20 named small categories are the robots' data; the two ``others``
categories never go to robots and become the server's auxiliary / pretraining set.

The shipped mapping (``cornell_objects.csv`` beside this file: object name, its image count in the
real dataset, large and small category, and a note where the placement needs one) reproduces Table
I's counts exactly on the real dataset. Two placements are forced by arithmetic rather than
semantics (see docs/data.md): every odd-count category needs its own odd-count object name.

Category keys are the small-category names, except that the two ``others`` are ``home_others`` and
``office_others``.
"""

from __future__ import annotations

import csv
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from ..errors import DataError

DEFAULT_MAP = Path(__file__).with_name("cornell_objects.csv")

# Paper Table I, in its order: (large category, category key, images).
TABLE_I: tuple[tuple[str, str, int], ...] = (
    ("home", "bottle", 71),
    ("home", "box", 28),
    ("home", "cooking", 35),
    ("home", "cup&bowl", 44),
    ("home", "fruits", 76),
    ("home", "shaver", 24),
    ("home", "snack", 27),
    ("home", "sponge", 16),
    ("home", "toothbrush", 24),
    ("home", "toothpaste", 24),
    ("home", "can", 12),
    ("home", "home_others", 35),
    ("office", "cap", 22),
    ("office", "electronics", 86),
    ("office", "glasses", 36),
    ("office", "scissors", 28),
    ("office", "lock", 17),
    ("office", "pen", 44),
    ("office", "shoes", 40),
    ("office", "tape", 31),
    ("office", "tools", 32),
    ("office", "office_others", 133),
)
OTHERS = ("home_others", "office_others")
# The 20 named categories, one per robot (robot k's dominant category is ROBOT_CATEGORIES[k]).
ROBOT_CATEGORIES: tuple[str, ...] = tuple(key for _, key, _ in TABLE_I if key not in OTHERS)
LARGE_OF: dict[str, str] = {key: large for large, key, _ in TABLE_I}


def display_name(key: str) -> str:
    """Name as printed in Table I (``home_others`` -> ``others``)."""
    return "others" if key in OTHERS else key


@dataclass(frozen=True)
class ObjectCategory:
    large: str
    category: str  # category key


def load_category_map(path: str | Path | None = None) -> dict[str, ObjectCategory]:
    """Read an object-name -> category map (CSV with columns object_name, large_category,
    small_category)."""
    path = Path(path) if path is not None else DEFAULT_MAP
    if not path.is_file():
        raise DataError(f"{path}: category map not found")
    mapping: dict[str, ObjectCategory] = {}
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        missing = {"object_name", "large_category", "small_category"} - set(reader.fieldnames or ())
        if missing:
            raise DataError(f"{path}: missing column(s) {sorted(missing)}")
        for number, row in enumerate(reader, start=2):
            large, small = row["large_category"].strip(), row["small_category"].strip()
            key = f"{large}_others" if small == "others" else small
            if LARGE_OF.get(key) != large:
                raise DataError(f"{path}, line {number}: {large}/{small} is not a Table I category")
            name = row["object_name"].strip()
            if name in mapping:
                raise DataError(f"{path}, line {number}: object name {name!r} listed twice")
            mapping[name] = ObjectCategory(large, key)
    return mapping


def recategorise(
    object_names: dict[int, str], mapping: dict[str, ObjectCategory], source: str = "z.txt"
) -> dict[int, ObjectCategory]:
    """Category of every image; an object name missing from the map is an error naming it."""
    unknown = sorted({name for name in object_names.values() if name not in mapping})
    if unknown:
        examples = ", ".join(
            f"{name!r} (image {min(i for i, n in object_names.items() if n == name):04d})"
            for name in unknown[:5]
        )
        raise DataError(
            f"{source}: {len(unknown)} object name(s) missing from the category map: {examples}"
        )
    return {image_id: mapping[name] for image_id, name in object_names.items()}


def table_i_markdown(counts: Counter) -> str:
    """Table I layout with our counts beside the paper's (a mismatch is marked)."""
    lines = ["| large category | small category (ours / paper) |", "|---|---|"]
    for large in ("home", "office"):
        keys = [(key, n) for lg, key, n in TABLE_I if lg == large]
        ours_total = sum(counts.get(k, 0) for k, _ in keys)
        paper_total = sum(n for _, n in keys)
        cells = ", ".join(
            f"{display_name(k)} {counts.get(k, 0)}"
            + ("" if counts.get(k, 0) == n else f" (paper {n})")
            for k, n in keys
        )
        lines.append(
            f"| {large} {ours_total}"
            + ("" if ours_total == paper_total else f" (paper {paper_total})")
            + f" | {cells} |"
        )
    return "\n".join(lines)
