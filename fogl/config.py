"""Typed, validated configuration built from ``params.yaml``.

Each stage reads only its own sections. A missing key, a wrong type or an out-of-range value raises
:class:`~fogl.errors.ConfigError` naming the key (``partition.n_robots``) and what is wrong.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError

_MISSING = object()


class Params:
    """A view of one section of params.yaml that knows its dotted path, for error messages."""

    def __init__(
        self, data: dict, path: str = "", source: str = "params.yaml", reads: set | None = None
    ):
        if not isinstance(data, dict):
            raise ConfigError(
                f"{source}: {path or 'top level'} must be a mapping, got {type(data).__name__}"
            )
        self.data, self.path, self.source = data, path, source
        # every dotted key read through this view or its sections (what a stage depends on)
        self.reads: set[str] = set() if reads is None else reads

    @classmethod
    def load(cls, path: str | Path = "params.yaml") -> Params:
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"{path}: parameter file not found")
        try:
            data = yaml.safe_load(path.read_text())
        except yaml.YAMLError as e:
            raise ConfigError(f"{path}: not valid YAML ({e})") from e
        return cls(data or {}, "", str(path))

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def with_overrides(self, overrides: dict[str, Any], source: str | None = None) -> Params:
        """A copy with each dotted key of ``overrides`` set to its value; a key these params do
        not have is an error (it would add a param that nothing reads)."""
        data = copy.deepcopy(self.data)
        where = source or self.source
        for dotted, value in overrides.items():
            node = data
            *parents, leaf = dotted.split(".")
            for k in parents:
                node = node.get(k) if isinstance(node, dict) else None
            if not isinstance(node, dict) or leaf not in node:
                raise ConfigError(f"{where}: {dotted} is not a key of {self.source}")
            node[leaf] = value
        return Params(data, self.path, where if source is None else f"{self.source} + {source}")

    def section(self, name: str) -> Params:
        if name not in self.data:
            raise ConfigError(f"{self.source}: missing section {self.key(name)}")
        return Params(self.data[name], self.key(name), self.source, self.reads)

    def get(
        self,
        name: str,
        kind: type,
        *,
        default: Any = _MISSING,
        low=None,
        high=None,
        low_open=False,
        high_open=False,
        choices=None,
    ):
        self.reads.add(self.key(name))
        if name not in self.data:
            if default is _MISSING:
                raise ConfigError(f"{self.source}: missing key {self.key(name)}")
            return default
        value = self.data[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if kind is int and isinstance(value, bool) or not isinstance(value, kind):
            raise ConfigError(
                f"{self.source}: {self.key(name)} = {value!r} must be of type {kind.__name__}"
            )
        if choices is not None and value not in choices:
            raise ConfigError(
                f"{self.source}: {self.key(name)} = {value!r} must be one of {list(choices)}"
            )
        if low is not None and (value < low or (low_open and value == low)):
            raise ConfigError(
                f"{self.source}: {self.key(name)} = {value!r} must be {'>' if low_open else '>='} "
                f"{low}"
            )
        if high is not None and (value > high or (high_open and value == high)):
            raise ConfigError(
                f"{self.source}: {self.key(name)} = {value!r} must be "
                f"{'<' if high_open else '<='} {high}"
            )
        return value

    def get_list(self, name: str, kind: type, default: Any = _MISSING) -> list:
        value = self.get(name, list, default=default)
        for i, item in enumerate(value):
            if not isinstance(item, kind):
                raise ConfigError(
                    f"{self.source}: {self.key(name)}[{i}] = {item!r} must be of type "
                    f"{kind.__name__}"
                )
        return value


HELDOUT_FOLDER = "heldout"
JACQUARD_DEPTHS = ("perfect", "stereo")  # data.jacquard_depth


@dataclass(frozen=True)
class DataConfig:
    cornell_dir: Path
    jacquard_dir: Path
    category_map: Path | None
    jacquard_depth: str

    @property
    def heldout_dir(self) -> Path | None:
        """``<cornell_dir>/heldout``, a Cornell-layout folder of more views of the Cornell set's
        objects, scored with the test split; None where there is none (a real Cornell folder)."""
        folder = self.cornell_dir / HELDOUT_FOLDER
        return folder if folder.is_dir() else None

    @classmethod
    def from_params(cls, p: Params) -> DataConfig:
        d = p.section("data")
        return cls(
            Path(d.get("cornell_dir", str)),
            Path(d.get("jacquard_dir", str)),
            category_map(p),
            d.get("jacquard_depth", str, choices=JACQUARD_DEPTHS),
        )


CALIBRATION_RAW = Path("data/calibration/raw")  # calibration_generate's output


def calibration_data(p: Params) -> DataConfig:
    """The calibration draw's raw folders (``data/calibration/raw/``), read as ``data.*`` reads
    the tables' (its category map and Jacquard depth)."""
    return DataConfig(
        CALIBRATION_RAW / "synthetic-cornell",
        CALIBRATION_RAW / "synthetic-jacquard",
        category_map(p),
        p.section("data").get("jacquard_depth", str, choices=JACQUARD_DEPTHS),
    )


def category_map(p: Params) -> Path | None:
    """``data.category_map``: a CSV ``object_name,large_category,small_category``; None (``""``)
    is the shipped Table I map."""
    value = p.section("data").get("category_map", str, default="")
    return Path(value) if value else None


@dataclass(frozen=True)
class CornellDraw:
    """One draw of the synthetic Cornell-layout set and its held-out views: the generator seed,
    the views per object instance, the held-out views per robot-category instance, and the
    rendering processes (``generate.*``, the seed apart)."""

    seed: int
    views_per_object: int
    heldout_views_per_object: int
    workers: int

    @classmethod
    def from_params(cls, p: Params, seed: int) -> CornellDraw:
        g = p.section("generate")
        return cls(
            seed,
            g.get("cornell_views_per_object", int, low=1),
            g.get("heldout_views_per_object", int, low=1),
            g.get("workers", int, low=1),
        )


@dataclass(frozen=True)
class GenerateConfig:
    seed: int
    cornell_views_per_object: int
    heldout_views_per_object: int
    jacquard_objects: int
    jacquard_scenes_per_object: int
    jacquard_size_px: int  # the scenes' render size (Jacquard's own: 1024)
    workers: int

    @classmethod
    def from_params(cls, p: Params, seed: int | None = None) -> GenerateConfig:
        """``generate.*``; with ``seed``, that draw instead of ``generate.seed`` (not read)."""
        g = p.section("generate")
        cornell = CornellDraw.from_params(p, g.get("seed", int, low=0) if seed is None else seed)
        return cls(
            cornell.seed,
            cornell.views_per_object,
            cornell.heldout_views_per_object,
            g.get("jacquard_objects", int, low=1),
            g.get("jacquard_scenes_per_object", int, low=1),
            g.get("jacquard_size_px", int, low=64, high=4096),
            cornell.workers,
        )


@dataclass(frozen=True)
class CalibrationConfig:
    """The studies on the calibration draw (``calibration.*``): the generator seed of the
    benchmark they run on (another draw than the tables', whose images they never score), the
    number of folds the held-out-object split deals the Cornell objects to, and their seeds (the
    study budget's, fewer where an hour allows fewer)."""

    generate_seed: int
    object_folds: int
    seeds: tuple[int, ...]  # the studies on the calibration draw run once per seed
    short_rounds: int  # leave-one-category-out and the transfer: this many study-budget rounds

    @classmethod
    def from_params(cls, p: Params) -> CalibrationConfig:
        c = p.section("calibration")
        return cls(
            calibration_seed(p),
            c.get("object_folds", int, low=2),
            seed_list(c),
            c.get("short_rounds", int, low=1),
        )

    def check_apart(self, tables: GenerateConfig, source: str) -> None:
        """The calibration draw must not be the tables' benchmark."""
        if self.generate_seed == tables.seed:
            raise ConfigError(
                f"{source}: calibration.generate_seed = {self.generate_seed} equals generate.seed: "
                "the calibration must run on another draw of the benchmark than the tables', so "
                "that it never trains on or scores the tables' images"
            )


def calibration_seed(p: Params) -> int:
    """``calibration.generate_seed``: the generator seed of the calibration draw."""
    return p.section("calibration").get("generate_seed", int, low=0)


def seed_list(section: Params) -> tuple[int, ...]:
    """A section's ``seeds``: distinct integers >= 0, at least one (a seed deals the partition
    and draws the initial model and every training step)."""
    seeds = tuple(section.get_list("seeds", int))
    if not seeds:
        raise ConfigError(f"{section.source}: {section.key('seeds')} = [] must name a seed")
    if any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise ConfigError(
            f"{section.source}: {section.key('seeds')} = {list(seeds)} must be distinct "
            "integers >= 0"
        )
    return seeds


BUDGETS = ("study", "sweep")  # params.yaml's sections study_budget and sweep_budget


@dataclass(frozen=True)
class Budget:
    """One of the two training budgets (``study_budget``, ``sweep_budget``): how long the robots
    train, at what working resolution, and over which seeds. Every other setting (optimiser,
    augmentation, FOGL's knobs, the data) is shared. The *study budget* runs the focus experiment
    and the studies (studies/dvc.yaml), the *sweep budget* the five table stages."""

    name: str  # study | sweep
    seeds: tuple[int, ...]  # every run at this budget runs once per seed
    size_px: int  # working resolution: the prepared images are size_px x size_px
    rounds: int  # communication rounds R
    local_epochs: int  # local epochs E per round
    lr_decay: float  # the learning rate x this every round
    evaluate_every: int  # test accuracy every k rounds (and at the last)

    @property
    def section(self) -> str:
        return f"{self.name}_budget"

    @classmethod
    def from_params(cls, p: Params, name: str, seeds: tuple[int, ...] | None = None) -> Budget:
        """The budget ``name`` (study | sweep); with ``seeds``, over those instead of its own
        (whose key is then not read)."""
        b = _budget_section(p, name)
        return cls(
            name,
            seed_list(b) if seeds is None else tuple(seeds),
            working_size(p, name),
            b.get("rounds", int, low=2),  # FOGL needs a round for Step 2
            b.get("local_epochs", int, low=1),
            b.get("lr_decay", float, low=0.0, high=1.0, low_open=True),
            b.get("evaluate_every", int, low=1),
        )

    def text(self) -> str:
        """``16 rounds x 5 local epochs at 32 px, learning rate constant, seeds [0, 1]``."""
        lr = "constant" if self.lr_decay == 1.0 else f"x{self.lr_decay:g} a round"
        return (
            f"{self.rounds} rounds x {self.local_epochs} local epochs at {self.size_px} px, "
            f"learning rate {lr}, seeds {list(self.seeds)}"
        )


def _budget_section(p: Params, name: str) -> Params:
    if name not in BUDGETS:
        raise ValueError(f"unknown budget {name!r}; known: {list(BUDGETS)}")
    return p.section(f"{name}_budget")


def working_size(p: Params, budget: str) -> int:
    """A budget's ``size_px``, its working resolution: GR-ConvNet's two stride-2 convolutions
    and two transposed ones need it divisible by 4."""
    b = _budget_section(p, budget)
    size = b.get("size_px", int, low=8)
    if size % 4:
        raise ConfigError(f"{p.source}: {b.key('size_px')} = {size} must be divisible by 4")
    return size


def study_budget(p: Params) -> Budget:
    """``study_budget``: the focus experiment and the studies."""
    return Budget.from_params(p, "study")


def sweep_budget(p: Params) -> Budget:
    """``sweep_budget``: the five table stages."""
    return Budget.from_params(p, "sweep")


def calibration_budget(p: Params) -> Budget:
    """The study budget over ``calibration.seeds``: the studies on the calibration draw."""
    return Budget.from_params(p, "study", seed_list(p.section("calibration")))


@dataclass(frozen=True)
class PrepareConfig:
    size_px: int  # the budget's working resolution
    cornell_crop_px: int
    jacquard_crop_px: int

    @classmethod
    def from_params(cls, p: Params, budget: str) -> PrepareConfig:
        """The prepare section at ``budget``'s (study | sweep) working size."""
        s = p.section("prepare")
        return cls(
            working_size(p, budget),
            s.get("cornell_crop_px", int, low=8),
            s.get("jacquard_crop_px", int, low=8),
        )


def non_iid_ratio(p: Params) -> float:
    """The top-level ``r``: 0 = IID, 1 = every robot holds only its own category."""
    return p.get("r", float, low=0.0, high=1.0)


@dataclass(frozen=True)
class PartitionConfig:
    """How the robots' shards are dealt (the non-IID ratio r is the run's, not the section's;
    ``seed`` is the run's, see :meth:`fogl.experiments.settings.Settings.with_seed`)."""

    seed: int
    n_robots: int
    test_fraction: float
    val_fraction: float
    robot_categories: tuple[str, ...]

    @classmethod
    def from_params(cls, p: Params, seed: int) -> PartitionConfig:
        from .data.categories import ROBOT_CATEGORIES

        s = p.section("partition")
        robot_categories = tuple(
            s.get_list("robot_categories", str, default=list(ROBOT_CATEGORIES))
        )
        unknown = [c for c in robot_categories if c not in ROBOT_CATEGORIES]
        if unknown:
            raise ConfigError(
                f"{p.source}: partition.robot_categories has unknown categories {unknown}; known: "
                f"{list(ROBOT_CATEGORIES)}"
            )
        n_robots = s.get("n_robots", int, low=1)
        if n_robots > len(robot_categories):
            raise ConfigError(
                f"{p.source}: partition.n_robots = {n_robots} is more robots than the "
                f"{len(robot_categories)} categories of partition.robot_categories (each robot is "
                "dominated by a category of its own)"
            )
        return cls(
            seed,
            n_robots,
            s.get("test_fraction", float, low=0.0, high=1.0, low_open=True, high_open=True),
            s.get("val_fraction", float, low=0.0, high=1.0, low_open=True, high_open=True),
            robot_categories,
        )
