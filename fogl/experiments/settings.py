"""The settings of a simulated run, from params.yaml: partition, model, training (and the
regressors' budget), FedProx, distillation, server, FOGL, pretraining and torch threads."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from ..compute import DEVICES, resolve_device
from ..config import Params, PartitionConfig, run_seeds, working_size
from ..data.augment import AugmentConfig
from ..data.views import N_VIEWS
from ..errors import ConfigError
from ..federated.server import BATCHNORM_MODES, DistillConfig
from ..federated.training import OPTIMIZERS, PRECISIONS, TrainConfig
from ..method.fogl import ENSEMBLE_WEIGHTS, LIGHT_ELIMINATION, FoglConfig
from ..models import ModelConfig


@dataclass(frozen=True)
class Settings:
    """Everything one simulated run needs, from params.yaml (seeds and the sections partition,
    model, train, regressors, fedprox, distill, server, fogl, pretrain, compute.torch_threads and
    compute.device)."""

    seed: int  # this run's seed (partition, initial model, training draws): see with_seed
    seeds: tuple[int, ...]  # every seed a table cell or the focus experiment runs over
    partition: PartitionConfig
    model: ModelConfig
    train: TrainConfig
    rounds: int
    evaluate_every: int
    prox_mu: float
    distill: DistillConfig
    aux_copies: int
    fogl: FoglConfig
    pretrain_epochs: int
    torch_threads: int
    device: str  # "cpu" | "cuda": compute.device resolved on this machine (part of a cell's key)
    deterministic: bool  # on CUDA: deterministic kernels (compute.deterministic)
    regressor_train: TrainConfig  # Exp 5's AlexNet / ResNet-50 (the default scale shrinks them)
    regressor_rounds: int
    regressor_step1_max_rounds: int

    def with_seed(self, seed: int) -> Settings:
        """The settings of the run with ``seed``: its partition is dealt with it too."""
        return replace(self, seed=seed, partition=replace(self.partition, seed=seed))

    def for_backbone(self, backbone: str) -> Settings:
        """The settings a backbone trains with (``model.name`` = ``backbone``): the regressors
        have their own budget."""
        model = replace(self.model, name=backbone)
        if backbone == "grconvnet":
            return replace(self, model=model)
        fogl = replace(self.fogl, step1_max_rounds=self.regressor_step1_max_rounds)
        return replace(
            self, model=model, train=self.regressor_train, rounds=self.regressor_rounds, fogl=fogl
        )

    @classmethod
    def load(cls, path: str | Path = "params.yaml", overrides: dict | None = None) -> Settings:
        """Settings from a params file, with ``overrides`` (dotted key -> value) applied first."""
        return cls.from_params(Params.load(path).with_overrides(overrides or {}))

    @classmethod
    def from_params(cls, p: Params) -> Settings:
        m, t, a = p.section("model"), p.section("train"), p.section("train").section("augment")
        g = p.section("regressors")
        d, f = p.section("distill"), p.section("fogl")
        model = ModelConfig(
            name="grconvnet",  # the tables' backbone; for_backbone switches it
            image_size=working_size(p),
            channel_size=m.get("channel_size", int, low=1),
            dropout=m.get("dropout", float, low=0.0, high=1.0, high_open=True),
            alexnet_input_px=m.get("alexnet_input_px", int, low=63),
            resnet50_input_px=m.get("resnet50_input_px", int, low=8),
            alexnet_hidden=m.get("alexnet_hidden", int, low=1),
            resnet50_width=m.get("resnet50_width", int, low=1),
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
            raise ConfigError(
                f"{p.source}: train.augment.zoom_min = {augment.zoom_min} exceeds zoom_max = "
                f"{augment.zoom_max}"
            )
        train = TrainConfig(
            epochs=t.get("local_epochs", int, low=1),
            batch_size=t.get("batch_size", int, low=2),
            optimizer=t.get("optimizer", str, choices=OPTIMIZERS),
            lr=t.get("lr", float, low=0.0, low_open=True),
            momentum=t.get("momentum", float, low=0.0, high=1.0, high_open=True),
            weight_decay=t.get("weight_decay", float, low=0.0),
            augment=augment,
            lr_decay=t.get("lr_decay", float, low=0.0, high=1.0, low_open=True),
            precision=t.get("precision", str, choices=PRECISIONS),
        )
        # "estimate" rather than null: `dvc exp run -S` rewrites a YAML null as an empty value
        bandwidth = f.get("bandwidth", object, default="estimate")
        if bandwidth in ("estimate", None):
            bandwidth = None
        elif (
            isinstance(bandwidth, bool) or not isinstance(bandwidth, (int, float)) or bandwidth <= 0
        ):
            raise ConfigError(
                f"{p.source}: fogl.bandwidth = {bandwidth!r} must be a positive number (points) or "
                "'estimate'"
            )
        fogl = FoglConfig(
            aux_eval_images=f.get("aux_eval_images", int, low=0),
            beta=f.get("beta", float, low=0.0),
            gamma=f.get("gamma", int, low=1),
            step1_max_rounds=f.get("step1_max_rounds", int, low=1),
            bandwidth=None if bandwidth is None else float(bandwidth),
            bandwidth_quantile=f.get("bandwidth_quantile", float, low=0.0, high=1.0, low_open=True),
            bandwidth_noise_floor=f.get("bandwidth_noise_floor", float, low=0.0),
            views=f.get("views", int, low=1, high=N_VIEWS),
            light_elimination=f.get("light_elimination", str, choices=LIGHT_ELIMINATION)
            == "auxiliary",
            aux_margin=f.get("aux_margin", float, low=0.0),
            aux_chunks=f.get("aux_chunks", int, low=1),
            ensemble=f.get("ensemble", str, choices=ENSEMBLE_WEIGHTS),
        )
        rounds = t.get("rounds", int, low=1)
        regressor_rounds = g.get("rounds", int, low=1)
        regressor_cap = g.get("step1_max_rounds", int, low=1)
        for cap_key, cap, budget_key, budget in (
            ("fogl.step1_max_rounds", fogl.step1_max_rounds, "train.rounds", rounds),
            ("regressors.step1_max_rounds", regressor_cap, "regressors.rounds", regressor_rounds),
        ):
            if cap >= budget:
                raise ConfigError(
                    f"{p.source}: {cap_key} = {cap} leaves no round for FOGL's Step 2 "
                    f"({budget_key} = {budget}); make it smaller"
                )
        distill = DistillConfig(
            d.get("steps", int, low=0),
            d.get("batch_size", int, low=2),
            d.get("lr", float, low=0.0, low_open=True),
            d.get("gt_weight", float, low=0.0),
            d.get("batchnorm", str, choices=BATCHNORM_MODES),
        )
        seeds = run_seeds(p)
        return cls(
            seed=seeds[0],
            seeds=seeds,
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
            device=resolve_device(
                p.section("compute").get("device", str, choices=DEVICES), "compute.device"
            ).type,
            deterministic=p.section("compute").get("deterministic", bool),
            regressor_train=replace(
                train,
                epochs=g.get("local_epochs", int, low=1),
                batch_size=g.get("batch_size", int, low=2),
            ),
            regressor_rounds=regressor_rounds,
            regressor_step1_max_rounds=regressor_cap,
        )
