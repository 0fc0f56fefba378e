"""One table cell = one simulated run: a method (Oracle, Ensemble, a base algorithm, or FOGL /
FOGL-l on a base algorithm) at a non-IID ratio, with a server scenario, a backbone and an initial
model. :func:`run_cell` is the single entry point the stages, the sweep and the tools share."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache

import numpy as np
import torch

from .config import Params, PartitionConfig, Settings
from .data.partition import make_partition
from .data.prepared import PreparedDataset
from .experiment import Environment, build_environment, initial_state
from .federated.algorithms import KNOWLEDGE_BASED, make_strategy
from .federated.baselines import train_ensemble, train_oracle
from .federated.data import GraspData
from .federated.loop import run_rounds
from .federated.training import local_train
from .method.fogl import FoglConfig, cluster_agreement, run_fogl
from .models import ModelConfig, build_model

METHODS = ("oracle", "ensemble", "fedavg", "fedprox", "fednova", "feddistill", "feddf")
VARIANTS = ("none", "fogl", "fogl-l")
INITS = ("scratch", "cornell", "jacquard")
_STREAM_PRETRAIN = 601


@dataclass(frozen=True)
class CellSpec:
    """What to run. ``r = 0`` is IID. ``scenario``: data on the server (none | cornell | jacquard).
    ``init``: scratch, or pretrained on the server's Cornell ``others`` / Jacquard set."""

    method: str
    r: float
    variant: str = "none"
    scenario: str = "none"
    backbone: str = "grconvnet"
    init: str = "scratch"

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; known: {METHODS}")
        if self.variant not in VARIANTS:
            raise ValueError(f"unknown variant {self.variant!r}; known: {VARIANTS}")
        if self.init not in INITS:
            raise ValueError(f"unknown init {self.init!r}; known: {INITS}")
        if self.variant != "none" and self.method in ("oracle", "ensemble"):
            raise ValueError("FOGL runs on a federated base algorithm, not on oracle/ensemble")
        needs_server_data = self.method in KNOWLEDGE_BASED or self.variant == "fogl-l" or self.init != "scratch"
        if needs_server_data and self.scenario == "none":
            raise ValueError(f"{self.label} needs data on the server (scenario cornell or jacquard)")

    @property
    def label(self) -> str:
        r = "IID" if self.r == 0 else f"r={self.r:g}"
        variant = "" if self.variant == "none" else f"{self.variant}-"
        return f"{variant}{self.method}|{r}|server={self.scenario}|{self.backbone}|init={self.init}"

    @property
    def key(self) -> str:
        """A file-name-safe identifier."""
        return self.label.replace("|", "__").replace("=", "-").replace("&", "and")


@dataclass
class CellResult:
    spec: CellSpec
    accuracy: float  # final grasp accuracy (%) on the test set
    history: list[dict]
    seconds: float
    bytes_down: int
    bytes_up: int
    fogl: dict | None = None  # Step-1 record, clusters, eliminations
    states: list = field(default_factory=list, repr=False)  # final model(s): one, or the ensemble's
    model_files: list = field(default_factory=list)  # where the sweep saved them
    models_note: str = ""

    def summary(self) -> dict:
        out = {"cell": self.spec.label, **asdict(self.spec), "accuracy": round(self.accuracy, 2), "seconds": round(self.seconds, 1), "bytes_down": self.bytes_down, "bytes_up": self.bytes_up}
        if self.fogl:
            out.update({k: self.fogl[k] for k in ("step1_rounds", "clusters", "eliminated")})
            out.update({k: round(v, 3) for k, v in cluster_agreement(self.fogl["clusters"], self.fogl["dominant_categories"]).items()})
        return out


@lru_cache(maxsize=16)
def _partition(categories: tuple, n_robots: int, robot_categories: tuple, r: float, test_fraction: float, val_fraction: float, seed: int) -> dict:
    return make_partition(list(categories), n_robots, list(robot_categories), r, test_fraction, val_fraction, seed)


def partition_for(cornell: PreparedDataset, part: PartitionConfig, r: float) -> dict:
    return _partition(tuple(cornell.categories), part.n_robots, part.robot_categories, r, part.test_fraction, part.val_fraction, part.seed)


def model_config(settings: Settings, backbone: str) -> ModelConfig:
    return replace(settings.model, name=backbone)


_PRETRAINED: dict = {}


def start_state(spec: CellSpec, env: Environment, settings: Settings, mc: ModelConfig, pretrain_data: GraspData | None) -> dict:
    """Random (seeded) weights, or those weights trained centrally on the server's set (Exp 4).

    The pretrained model depends only on the server's set and the settings, not on the cell, so a
    process computes it once per (init, settings) and reuses it."""
    state = initial_state(mc, settings.seed)
    if spec.init == "scratch":
        return state
    key = (spec.init, mc, settings.train, settings.pretrain_epochs, settings.seed, len(pretrain_data), tuple(pretrain_data.rows[:8].tolist()))
    if key not in _PRETRAINED:
        rng = np.random.default_rng(np.random.SeedSequence([settings.seed, _STREAM_PRETRAIN]))
        _PRETRAINED[key] = local_train(env.model, state, pretrain_data, settings.train, rng, epochs=settings.pretrain_epochs).state
    return {k: v.clone() for k, v in _PRETRAINED[key].items()}


def run_cell(spec: CellSpec, settings: Settings, cornell: PreparedDataset, jacquard: PreparedDataset | None, progress=None) -> CellResult:
    """Run one cell end to end (deterministic for a given seed and settings)."""
    settings = settings.for_backbone(spec.backbone)
    torch.set_num_threads(settings.torch_threads)
    t0 = time.perf_counter()
    partition = partition_for(cornell, settings.partition, spec.r)
    mc = model_config(settings, spec.backbone)
    env = build_environment(cornell, partition, mc, settings.train, settings.seed, spec.scenario, jacquard, settings.distill, settings.aux_copies)
    # the un-augmented server set: what FOGL scores models on, and what pretraining uses
    aux_eval = None
    if spec.scenario == "cornell":
        aux_eval = GraspData.from_prepared(cornell, partition["auxiliary"])
    elif spec.scenario == "jacquard":
        aux_eval = GraspData.from_prepared(jacquard)
    s0 = start_state(spec, env, settings, mc, aux_eval)
    rounds, every = settings.rounds, settings.evaluate_every
    fogl = None
    if spec.method == "oracle":
        res = train_oracle(env.model, env.robots, s0, rounds, env.test, settings.seed, every, progress)
        history, states = res.history, [res.state]
    elif spec.method == "ensemble":
        states, history = train_ensemble(env.model, env.robots, s0, rounds, env.test, every, progress)
    else:
        strategy = make_strategy(spec.method, settings.prox_mu)
        if spec.variant == "none":
            res = run_rounds(strategy, env.model, env.robots, env.server, s0, rounds, env.test, every, progress=progress)
            history, states = res.history, [res.state]
        else:
            cfg = replace(settings.fogl, light=spec.variant == "fogl-l")
            res = run_fogl(strategy, cfg, env.model, env.robots, env.server, s0, rounds, env.test, aux_eval, every, progress)
            history, states = res.history, res.cluster_states
            from .federated.evaluation import accuracy

            fogl = {
                "cluster_accuracy": [accuracy(env.model, s, env.test) for s in res.cluster_states],
                "step1_rounds": res.step1_rounds,
                "clusters": res.clusters,
                "eliminated": res.eliminated,
                "cluster_weights": res.cluster_weights,
                "dominant_categories": [r.dominant for r in env.robots],
                "step1": [asdict(r) for r in res.step1],
            }
    final = next(h.accuracy for h in reversed(history) if h.accuracy is not None)
    return CellResult(
        spec,
        float(final),
        [asdict(h) for h in history],
        time.perf_counter() - t0,
        int(sum(h.bytes_down for h in history)),
        int(sum(h.bytes_up for h in history)),
        fogl,
        states,
    )


def state_megabytes(states) -> float:
    return sum(t.numel() * t.element_size() for s in states for t in s.values()) / 1e6
