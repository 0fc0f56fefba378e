"""Splits and non-IID shards (pure index functions).

Given the category of every prepared Cornell image:

1. The two ``others`` categories go to the **server's auxiliary set** and never to robots.
2. The robots' categories are split image-wise, stratified by category, into the global **test
   set** (``test_fraction``, only for reported accuracy) and the **pool**.
3. Robot ``k``'s dominant category is ``robot_categories[k]``. For the non-IID ratio ``r`` robot
   ``k`` takes ``round(r * n)`` of the ``n`` pool images of its category; everything left over, from
   all categories, is shuffled and dealt evenly to all robots. ``r = 0`` is IID; ``r = 1`` gives
   each robot exactly its own category.
4. Each robot keeps ``round(val_fraction * n)`` (at least one) of its shard as its private
   **validation** set.

Named categories beyond the first ``n_robots`` are not used (so ``r = 1`` still means "only its own
category"). The test split and the per-category shuffles depend on the seed only, not on ``r``, so
every column of a table is scored on the same test images. Rounding is half-up.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence

import numpy as np

from ..errors import ConfigError
from .categories import OTHERS

_STREAM_TEST, _STREAM_POOL, _STREAM_DEAL, _STREAM_VALIDATION = 11, 12, 13, 14


def round_half_up(x: float) -> int:
    return int(math.floor(x + 0.5))


def _rng(seed: int, *stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, *stream]))


def indices_by_category(categories: Sequence[str]) -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for i, c in enumerate(categories):
        out.setdefault(c, []).append(i)
    return out


def stratified_split(
    by_category: dict[str, list[int]], fraction: float, seed: int
) -> tuple[list[int], list[int]]:
    """Split each category's images into (rest, held-out) with ``round(fraction * n)`` held out."""
    rest, held = [], []
    for k, category in enumerate(sorted(by_category)):
        idx = np.array(sorted(by_category[category]))
        perm = _rng(seed, _STREAM_TEST, k).permutation(len(idx))
        n_held = round_half_up(fraction * len(idx))
        held += idx[perm[:n_held]].tolist()
        rest += idx[perm[n_held:]].tolist()
    return sorted(rest), sorted(held)


def deal_shards(
    pool_by_category: dict[str, list[int]], robot_categories: Sequence[str], r: float, seed: int
) -> list[list[int]]:
    """Robot shards for non-IID ratio ``r`` (see the module docstring); returns sorted index
    lists."""
    shards: list[list[int]] = [[] for _ in robot_categories]
    leftover: list[int] = []
    for k, category in enumerate(robot_categories):
        idx = np.array(sorted(pool_by_category.get(category, [])), dtype=np.int64)
        perm = idx[_rng(seed, _STREAM_POOL, k).permutation(len(idx))]
        n_own = round_half_up(r * len(idx))
        shards[k] += perm[:n_own].tolist()
        leftover += perm[n_own:].tolist()
    deal = _rng(seed, _STREAM_DEAL)
    leftover = np.array(sorted(leftover), dtype=np.int64)[deal.permutation(len(leftover))]
    # even dealing: robots in a random order take turns, so shard sizes differ by at most one
    robot_order = deal.permutation(len(robot_categories))
    for turn, image in enumerate(leftover.tolist()):
        shards[robot_order[turn % len(robot_order)]].append(image)
    return [sorted(s) for s in shards]


def split_validation(
    shard: Sequence[int], val_fraction: float, seed: int, robot: int
) -> tuple[list[int], list[int]]:
    """(train, validation) of one robot's shard: ``max(1, round(val_fraction * n))`` validation
    images."""
    if len(shard) < 2:
        raise ConfigError(
            f"robot {robot} holds {len(shard)} image(s); it needs at least 2 to keep a validation "
            "set"
        )
    idx = np.array(sorted(shard))
    perm = _rng(seed, _STREAM_VALIDATION, robot).permutation(len(idx))
    n_val = max(1, round_half_up(val_fraction * len(idx)))
    return sorted(idx[perm[n_val:]].tolist()), sorted(idx[perm[:n_val]].tolist())


def make_partition(
    categories: Sequence[str],
    n_robots: int,
    robot_categories: Sequence[str],
    r: float,
    test_fraction: float,
    val_fraction: float,
    seed: int,
) -> dict:
    """The complete split for one ratio ``r``: test, auxiliary, and each robot's train/validation.

    Args:
        categories: category key of every prepared image (row order).
        n_robots: number of robots; robot ``k`` is dominated by ``robot_categories[k]``.
        robot_categories: candidate dominant categories in order (Table I order by default).

    Returns:
        A JSON-ready dict (indices are rows of the prepared dataset).
    """
    if not 0.0 <= r <= 1.0:
        raise ConfigError(
            f"r = {r} is outside [0, 1] (0 = IID, 1 = each robot holds only its category)"
        )
    for key, value in (
        ("partition.test_fraction", test_fraction),
        ("partition.val_fraction", val_fraction),
    ):
        if not 0.0 < value < 1.0:
            raise ConfigError(f"{key} = {value} must be strictly between 0 and 1")
    by_category = indices_by_category(categories)
    available = [c for c in robot_categories if c in by_category and c not in OTHERS]
    if n_robots < 1:
        raise ConfigError(f"partition.n_robots = {n_robots} must be at least 1")
    if n_robots > len(available):
        raise ConfigError(
            f"partition.n_robots = {n_robots} is more robots than the {len(available)} categories "
            f"with images ({', '.join(available)})"
        )
    dominant = available[:n_robots]
    aux = sorted(i for c in OTHERS for i in by_category.get(c, []))
    used = {c: by_category[c] for c in dominant}
    pool, test = stratified_split(used, test_fraction, seed)
    pool_set = set(pool)
    pool_by_category = {c: [i for i in idx if i in pool_set] for c, idx in used.items()}
    shards = deal_shards(pool_by_category, dominant, r, seed)
    robots = []
    for k, shard in enumerate(shards):
        train, val = split_validation(shard, val_fraction, seed, k)
        robots.append(
            {"robot": k, "dominant_category": dominant[k], "train": train, "validation": val}
        )
    unused = sorted(
        i for c, idx in by_category.items() if c not in dominant and c not in OTHERS for i in idx
    )
    return {
        "r": r,
        "seed": seed,
        "n_robots": n_robots,
        "test": test,
        "auxiliary": aux,
        "unused": unused,
        "robots": robots,
    }


def shard_statistics(partition: dict, categories: Sequence[str]) -> list[dict]:
    """Per-robot category histogram (train + validation) with sizes; one dict per robot."""
    names = sorted(
        {
            categories[i]
            for robot in partition["robots"]
            for i in robot["train"] + robot["validation"]
        }
    )
    rows = []
    for robot in partition["robots"]:
        counts = Counter(categories[i] for i in robot["train"] + robot["validation"])
        own = counts.get(robot["dominant_category"], 0)
        total = len(robot["train"]) + len(robot["validation"])
        rows.append(
            {
                "robot": robot["robot"],
                "dominant_category": robot["dominant_category"],
                "n_train": len(robot["train"]),
                "n_validation": len(robot["validation"]),
                "dominant_share": round(own / total, 4) if total else 0.0,
                **{f"n_{c}": counts.get(c, 0) for c in names},
            }
        )
    return rows
