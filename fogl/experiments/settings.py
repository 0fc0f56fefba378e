"""The settings of a simulated run, from params.yaml: one of the two budgets (rounds, local
epochs, learning-rate decay, working resolution, seeds), and the shared sections: partition,
model, training (and the regressors' own epochs and batch), FedProx, distillation, server, FOGL,
pretraining and torch threads."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from ..compute import DEVICES, resolve_device
from ..config import Budget, Params, PartitionConfig
from ..data.augment import AugmentConfig
from ..data.views import N_VIEWS
from ..errors import ConfigError
from ..federated.server import BATCHNORM_MODES, DistillConfig
from ..federated.training import OPTIMIZERS, PRECISIONS, TrainConfig
from ..method.fogl import ENSEMBLE_WEIGHTS, LIGHT_ELIMINATION, FoglConfig
from ..models import ModelConfig


@dataclass(frozen=True)
class Settings:
    """Everything one simulated run needs, from params.yaml (one budget, and the sections
    partition, model, train, regressors, fedprox, distill, server, fogl, pretrain,
    compute.torch_threads, compute.device and compute.deterministic)."""

    budget: str  # the budget's name: study | sweep
    seed: int  # this run's seed (partition, initial model, training draws): see with_seed
    seeds: tuple[int, ...]  # the budget's seeds: every cell or focus run runs once per seed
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
    regressor_train: TrainConfig  # Exp 5's AlexNet / ResNet-50: their own epochs and batch

    @property
    def budget_now(self) -> Budget:
        """The budget these settings train at (after any change to their rounds or seeds)."""
        return Budget(
            self.budget,
            self.seeds,
            self.model.image_size,
            self.rounds,
            self.train.epochs,
            self.train.lr_decay,
            self.evaluate_every,
        )

    def judged(self) -> Settings:
        """These settings with every FOGL elimination judged on the test set (a study's
        diagnosis: the runs' models and accuracies are the same, their records say more)."""
        return replace(self, fogl=replace(self.fogl, judge_eliminations=True))

    def with_seed(self, seed: int) -> Settings:
        """The settings of the run with ``seed``: its partition is dealt with it too."""
        return replace(self, seed=seed, partition=replace(self.partition, seed=seed))

    def for_backbone(self, backbone: str) -> Settings:
        """The settings a backbone trains with (``model.name`` = ``backbone``): the regressors
        train the budget's rounds with their own local epochs and batch."""
        model = replace(self.model, name=backbone)
        if backbone == "grconvnet":
            return replace(self, model=model)
        return replace(self, model=model, train=self.regressor_train)

    @classmethod
    def load(
        cls, path: str | Path = "params.yaml", overrides: dict | None = None, *, budget: str
    ) -> Settings:
        """Settings at ``budget`` (study | sweep) from a params file, with ``overrides`` (dotted
        key -> value) applied first."""
        return cls.from_params(Params.load(path).with_overrides(overrides or {}), budget)

    @classmethod
    def from_params(cls, p: Params, budget: str | Budget) -> Settings:
        """The settings at ``budget`` (its name, or the budget itself)."""
        b = budget if isinstance(budget, Budget) else Budget.from_params(p, budget)
        t, a = p.section("train"), p.section("train").section("augment")
        d, f = p.section("distill"), p.section("fogl")
        model = model_config(p, b.size_px)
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
            epochs=b.local_epochs,
            batch_size=t.get("batch_size", int, low=2),
            optimizer=t.get("optimizer", str, choices=OPTIMIZERS),
            lr=t.get("lr", float, low=0.0, low_open=True),
            momentum=t.get("momentum", float, low=0.0, high=1.0, high_open=True),
            weight_decay=t.get("weight_decay", float, low=0.0),
            augment=augment,
            lr_decay=b.lr_decay,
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
            step1_max_rounds=step1_cap(
                f.get("step1_max_share", float, low=0.0, high=1.0, low_open=True, high_open=True),
                b.rounds,
            ),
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
        distill = DistillConfig(
            d.get("steps", int, low=0),
            d.get("batch_size", int, low=2),
            d.get("lr", float, low=0.0, low_open=True),
            d.get("gt_weight", float, low=0.0),
            d.get("batchnorm", str, choices=BATCHNORM_MODES),
        )
        return cls(
            budget=b.name,
            seed=b.seeds[0],
            seeds=b.seeds,
            partition=PartitionConfig.from_params(p, b.seeds[0]),
            model=model,
            train=train,
            rounds=b.rounds,
            evaluate_every=b.evaluate_every,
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
            regressor_train=replace(train, **regressor_schedule(p)),
        )


def model_config(p: Params, image_size: int) -> ModelConfig:
    """params.yaml's ``model`` section at ``image_size`` px: GR-ConvNet, the tables' backbone
    (:meth:`Settings.for_backbone` switches it), and the regressors' sizes."""
    m = p.section("model")
    return ModelConfig(
        name="grconvnet",
        image_size=image_size,
        channel_size=m.get("channel_size", int, low=1),
        dropout=m.get("dropout", float, low=0.0, high=1.0, high_open=True),
        alexnet_input_px=m.get("alexnet_input_px", int, low=63),
        resnet50_input_px=m.get("resnet50_input_px", int, low=8),
        alexnet_hidden=m.get("alexnet_hidden", int, low=1),
        resnet50_width=m.get("resnet50_width", int, low=1),
        quality_sigma_px=m.get("quality_sigma_px", float, low=0.0),
        jaw_ratio=m.get("jaw_ratio", float, low=0.0, low_open=True),
    )


def regressor_schedule(p: Params) -> dict:
    """Exp 5's AlexNet and ResNet-50's own local epochs and batch (``regressors``)."""
    g = p.section("regressors")
    return {
        "epochs": g.get("local_epochs", int, low=1),
        "batch_size": g.get("batch_size", int, low=2),
    }


def step1_cap(share: float, rounds: int) -> int:
    """FOGL's cap on Step 1 at a budget of ``rounds``: ``fogl.step1_max_share`` of them, rounded
    down, at least one (the paper's profile: 25 of 50). A share below 1 of at least two rounds
    always leaves Step 2 a round."""
    return max(1, min(rounds - 1, int(share * rounds)))
