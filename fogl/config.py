"""Typed, validated configuration built from ``params.yaml``.

Each stage reads only its own sections. A missing key, a wrong type or an out-of-range value raises
:class:`~fogl.errors.ConfigError` naming the key (``partition.n_robots``) and what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError

_MISSING = object()


class Params:
    """A view of one section of params.yaml that knows its dotted path, for error messages."""

    def __init__(self, data: dict, path: str = "", source: str = "params.yaml"):
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: {path or 'top level'} must be a mapping, got {type(data).__name__}")
        self.data, self.path, self.source = data, path, source

    @classmethod
    def load(cls, path: str | Path = "params.yaml") -> "Params":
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

    def section(self, name: str) -> "Params":
        if name not in self.data:
            raise ConfigError(f"{self.source}: missing section {self.key(name)}")
        return Params(self.data[name], self.key(name), self.source)

    def get(self, name: str, kind: type, *, default: Any = _MISSING, low=None, high=None, low_open=False, high_open=False, choices=None):
        if name not in self.data:
            if default is _MISSING:
                raise ConfigError(f"{self.source}: missing key {self.key(name)}")
            return default
        value = self.data[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if kind is int and isinstance(value, bool) or not isinstance(value, kind):
            raise ConfigError(f"{self.source}: {self.key(name)} = {value!r} must be of type {kind.__name__}")
        if choices is not None and value not in choices:
            raise ConfigError(f"{self.source}: {self.key(name)} = {value!r} must be one of {list(choices)}")
        if low is not None and (value < low or (low_open and value == low)):
            raise ConfigError(f"{self.source}: {self.key(name)} = {value!r} must be {'>' if low_open else '>='} {low}")
        if high is not None and (value > high or (high_open and value == high)):
            raise ConfigError(f"{self.source}: {self.key(name)} = {value!r} must be {'<' if high_open else '<='} {high}")
        return value

    def get_list(self, name: str, kind: type, default: Any = _MISSING) -> list:
        value = self.get(name, list, default=default)
        for i, item in enumerate(value):
            if not isinstance(item, kind):
                raise ConfigError(f"{self.source}: {self.key(name)}[{i}] = {item!r} must be of type {kind.__name__}")
        return value


@dataclass(frozen=True)
class DataConfig:
    cornell_dir: Path
    jacquard_dir: Path
    category_map: Path | None
    jacquard_depth: str

    @classmethod
    def from_params(cls, p: Params) -> "DataConfig":
        d = p.section("data")
        category_map = d.get("category_map", str, default="")
        return cls(
            Path(d.get("cornell_dir", str)),
            Path(d.get("jacquard_dir", str)),
            Path(category_map) if category_map else None,
            d.get("jacquard_depth", str, choices=("perfect", "stereo")),
        )


@dataclass(frozen=True)
class GenerateConfig:
    seed: int
    cornell_views_per_object: int
    jacquard_objects: int
    jacquard_scenes_per_object: int
    workers: int

    @classmethod
    def from_params(cls, p: Params) -> "GenerateConfig":
        g = p.section("generate")
        return cls(
            p.get("seed", int, low=0),
            g.get("cornell_views_per_object", int, low=1),
            g.get("jacquard_objects", int, low=1),
            g.get("jacquard_scenes_per_object", int, low=1),
            g.get("workers", int, low=1),
        )


@dataclass(frozen=True)
class PrepareConfig:
    size_px: int
    cornell_crop_px: int
    jacquard_crop_px: int

    @classmethod
    def from_params(cls, p: Params) -> "PrepareConfig":
        s = p.section("prepare")
        return cls(s.get("size_px", int, low=8), s.get("cornell_crop_px", int, low=8), s.get("jacquard_crop_px", int, low=8))


@dataclass(frozen=True)
class PartitionConfig:
    seed: int
    r: float
    n_robots: int
    test_fraction: float
    val_fraction: float
    robot_categories: tuple[str, ...]

    @classmethod
    def from_params(cls, p: Params, r: float | None = None) -> "PartitionConfig":
        from .data.categories import ROBOT_CATEGORIES

        s = p.section("partition")
        robot_categories = tuple(s.get_list("robot_categories", str, default=list(ROBOT_CATEGORIES)))
        unknown = [c for c in robot_categories if c not in ROBOT_CATEGORIES]
        if unknown:
            raise ConfigError(f"{p.source}: partition.robot_categories has unknown categories {unknown}; known: {list(ROBOT_CATEGORIES)}")
        return cls(
            p.get("seed", int, low=0),
            p.get("r", float, low=0.0, high=1.0) if r is None else r,
            s.get("n_robots", int, low=1),
            s.get("test_fraction", float, low=0.0, high=1.0, low_open=True, high_open=True),
            s.get("val_fraction", float, low=0.0, high=1.0, low_open=True, high_open=True),
            robot_categories,
        )


@dataclass(frozen=True)
class Settings:
    """Everything one simulated run needs, from params.yaml (sections partition, model, train,
    fedprox, distill, server, fogl, pretrain, compute)."""

    seed: int
    partition: PartitionConfig
    model: "ModelConfig"
    train: "TrainConfig"
    rounds: int
    evaluate_every: int
    prox_mu: float
    distill: "DistillConfig"
    aux_copies: int
    fogl: "FoglConfig"
    pretrain_epochs: int
    torch_threads: int
    regressor_train: "TrainConfig"  # Exp 5's AlexNet / ResNet-50 (the default scale shrinks them)
    regressor_rounds: int
    regressor_step1_max_rounds: int

    def for_backbone(self, backbone: str) -> "Settings":
        """The settings a backbone trains with: the regressors have their own budget."""
        from dataclasses import replace

        if backbone == "grconvnet":
            return self
        fogl = replace(self.fogl, step1_max_rounds=self.regressor_step1_max_rounds)
        return replace(self, train=self.regressor_train, rounds=self.regressor_rounds, fogl=fogl)

    @classmethod
    def from_params(cls, p: Params) -> "Settings":
        from .data.augment import AugmentConfig
        from .federated.server import DistillConfig
        from .federated.training import OPTIMIZERS, PRECISIONS, TrainConfig
        from .method.fogl import ENSEMBLE_WEIGHTS, FoglConfig
        from .models import MODEL_NAMES, ModelConfig

        from dataclasses import replace

        m, t, a = p.section("model"), p.section("train"), p.section("train").section("augment")
        g = p.section("regressors")
        d, f = p.section("distill"), p.section("fogl")
        model = ModelConfig(
            name=p.get("backbone", str, choices=MODEL_NAMES),
            image_size=p.section("prepare").get("size_px", int, low=8),
            channel_size=m.get("channel_size", int, low=1),
            dropout=m.get("dropout", float, low=0.0, high=1.0, high_open=True),
            alexnet_input_px=m.get("alexnet_input_px", int, low=63),
            resnet50_input_px=m.get("resnet50_input_px", int, low=8),
            alexnet_hidden=m.get("alexnet_hidden", int, low=1),
            quality_sigma_px=m.get("quality_sigma_px", float, low=0.0),
            jaw_ratio=m.get("jaw_ratio", float, low=0.0, low_open=True),
        )
        augment = AugmentConfig(
            a.get("rotation_deg", float, low=0.0, high=180.0),
            a.get("zoom_min", float, low=0.0, low_open=True),
            a.get("zoom_max", float, low=0.0, low_open=True),
            a.get("shift_px", float, low=0.0),
        )
        if augment.zoom_min > augment.zoom_max:
            raise ConfigError(f"{p.source}: train.augment.zoom_min = {augment.zoom_min} exceeds zoom_max = {augment.zoom_max}")
        train = TrainConfig(
            epochs=t.get("local_epochs", int, low=1),
            batch_size=t.get("batch_size", int, low=2),
            optimizer=t.get("optimizer", str, choices=OPTIMIZERS),
            lr=t.get("lr", float, low=0.0, low_open=True),
            momentum=t.get("momentum", float, low=0.0, high=1.0, high_open=True),
            weight_decay=t.get("weight_decay", float, low=0.0),
            augment=augment,
            lr_decay=t.get("lr_decay", float, low=0.0, high=1.0, low_open=True),
            precision=t.get("precision", str, choices=PRECISIONS, default="float32"),
        )
        bandwidth = f.get("bandwidth", object, default=None)
        if bandwidth is not None and (isinstance(bandwidth, bool) or not isinstance(bandwidth, (int, float)) or bandwidth <= 0):
            raise ConfigError(f"{p.source}: fogl.bandwidth = {bandwidth!r} must be a positive number or null (estimate)")
        fogl = FoglConfig(
            aux_eval_images=f.get("aux_eval_images", int, low=0),
            beta=f.get("beta", float, low=0.0),
            gamma=f.get("gamma", int, low=1),
            step1_max_rounds=f.get("step1_max_rounds", int, low=1),
            bandwidth=None if bandwidth is None else float(bandwidth),
            bandwidth_quantile=f.get("bandwidth_quantile", float, low=0.0, high=1.0, low_open=True),
            aux_margin=f.get("aux_margin", float, low=0.0),
            aux_chunks=f.get("aux_chunks", int, low=1),
            ensemble=f.get("ensemble", str, choices=ENSEMBLE_WEIGHTS),
        )
        rounds = t.get("rounds", int, low=1)
        regressor_rounds = g.get("rounds", int, low=1)
        regressor_cap = g.get("step1_max_rounds", int, low=1)
        for cap_key, cap, budget_key, budget in (("fogl.step1_max_rounds", fogl.step1_max_rounds, "train.rounds", rounds), ("regressors.step1_max_rounds", regressor_cap, "regressors.rounds", regressor_rounds)):
            if cap >= budget:
                raise ConfigError(f"{p.source}: {cap_key} = {cap} leaves no round for FOGL's Step 2 ({budget_key} = {budget}); make it smaller")
        distill = DistillConfig(d.get("steps", int, low=0), d.get("batch_size", int, low=2), d.get("lr", float, low=0.0, low_open=True), d.get("gt_weight", float, low=0.0))
        return cls(
            seed=p.get("seed", int, low=0),
            partition=PartitionConfig.from_params(p),
            model=model,
            train=train,
            rounds=rounds,
            evaluate_every=t.get("evaluate_every", int, low=1),
            prox_mu=p.section("fedprox").get("mu", float, low=0.0),
            distill=distill,
            aux_copies=p.section("server").get("aux_copies", int, low=1),
            fogl=fogl,
            pretrain_epochs=p.section("pretrain").get("epochs", int, low=1),
            torch_threads=p.section("compute").get("torch_threads", int, low=1),
            regressor_train=replace(train, epochs=g.get("local_epochs", int, low=1), batch_size=g.get("batch_size", int, low=2)),
            regressor_rounds=regressor_rounds,
            regressor_step1_max_rounds=regressor_cap,
        )
