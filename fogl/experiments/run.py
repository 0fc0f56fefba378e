"""Building and running one simulated run. :func:`build_run` is the one way to build a run; the
table cells, the focus stages, the benchmarks, the tools and the tests all go through it."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch

from ..compute import deterministic_cuda
from ..config import PartitionConfig
from ..data.partition import make_partition
from ..data.prepared import PreparedDataset, load_prepared
from ..federated.algorithms import Strategy, make_strategy
from ..federated.baselines import train_ensemble, train_oracle
from ..federated.environment import Environment, Schedule, build_environment, initial_state
from ..federated.evaluation import accuracy
from ..federated.loop import run_rounds
from ..federated.messages import State
from ..federated.training import local_train
from ..method.fogl import FoglConfig, FoglResult, run_fogl
from .settings import Settings
from .spec import CellResult, CellSpec

_STREAM_PRETRAIN = 601


@dataclass(frozen=True)
class Datasets:
    """The prepared data a run draws on: Cornell (robots, test split, the ``others`` server set),
    the held-out views scored with the test split, and, when prepared, the Jacquard-layout
    server set."""

    cornell: PreparedDataset
    jacquard: PreparedDataset | None = None
    heldout: PreparedDataset | None = None

    @classmethod
    def load(
        cls,
        cornell_dir: str | Path,
        jacquard_dir: str | Path | None = None,
        heldout_dir: str | Path | None = None,
    ) -> Datasets:
        """The prepared folders; a Jacquard folder that does not exist and a held-out folder
        without images (the prepare stage's where ``<cornell_dir>/heldout`` is absent) are left
        out."""
        has_jacquard = jacquard_dir is not None and Path(jacquard_dir).exists()
        has_heldout = heldout_dir is not None and (Path(heldout_dir) / "rgb.npy").exists()
        return cls(
            load_prepared(cornell_dir),
            load_prepared(jacquard_dir) if has_jacquard else None,
            load_prepared(heldout_dir) if has_heldout else None,
        )


@dataclass
class Run:
    """One built run: the spec, its backbone's settings and the federation; the start model is
    made on first use (Exp 4's pretraining is not free)."""

    spec: CellSpec
    settings: Settings  # already for the spec's backbone (Settings.for_backbone)
    env: Environment
    build_seconds: float = 0.0
    _start: State | None = field(default=None, repr=False)

    @property
    def start(self) -> State:
        if self._start is None:
            self._start = start_state(self.spec, self.env, self.settings)
        return self._start

    @property
    def schedule(self) -> Schedule:
        return Schedule(self.settings.rounds, self.settings.evaluate_every)

    @property
    def strategy(self) -> Strategy:
        return make_strategy(self.spec.method, self.settings.prox_mu)

    @property
    def fogl_config(self) -> FoglConfig:
        return replace(self.settings.fogl, light=self.spec.variant == "fogl-l")

    def execute(self, progress=None) -> CellResult:
        """Run the spec's method end to end (deterministic for a given seed and settings)."""
        t0 = time.perf_counter()
        spec, env, schedule = self.spec, self.env, self.schedule
        start_accuracy = accuracy(env.model, self.start, env.test)  # before training touches it
        fogl = None
        if spec.method == "oracle":
            res = train_oracle(env, self.start, schedule, progress)
            history, states = res.history, [res.state]
        elif spec.method == "ensemble":
            states, history = train_ensemble(env, self.start, schedule, progress)
        elif spec.variant == "none":
            res = run_rounds(self.strategy, env, self.start, schedule, progress=progress)
            history, states = res.history, [res.state]
        else:
            res = run_fogl(self.strategy, self.fogl_config, env, self.start, schedule, progress)
            history, states = res.history, res.cluster_states
            fogl = fogl_record(env, res)
        final = next(h.accuracy for h in reversed(history) if h.accuracy is not None)
        seconds = self.build_seconds + time.perf_counter() - t0
        result = CellResult.from_history(
            spec, final, [asdict(h) for h in history], seconds, fogl, states
        )
        result.n_test = len(env.test)
        result.start_accuracy = start_accuracy
        return result


def fogl_record(env: Environment, res: FoglResult) -> dict:
    """What a FOGL run leaves for the reports: the Step-1 record, the Step-2 clusters and
    eliminations, each cluster model's own test accuracy and the robots' categories."""
    return {
        "cluster_accuracy": [accuracy(env.model, s, env.test) for s in res.cluster_states],
        "step1_rounds": res.step1_rounds,
        "step1_by_rule": res.step1_by_rule,
        "clusters": res.clusters,
        "eliminated": res.eliminated,
        "cluster_weights": res.cluster_weights,
        "dominant_categories": [r.dominant for r in env.robots],
        "step1": [asdict(r) for r in res.step1],
    }


@lru_cache(maxsize=16)
def _partition(categories: tuple, cfg: PartitionConfig, r: float) -> dict:
    return make_partition(
        list(categories),
        cfg.n_robots,
        list(cfg.robot_categories),
        r,
        cfg.test_fraction,
        cfg.val_fraction,
        cfg.seed,
    )


def partition_for(cornell: PreparedDataset, cfg: PartitionConfig, r: float) -> dict:
    """The partition at non-IID ratio ``r`` (the partition stage writes the same one)."""
    return _partition(tuple(cornell.categories), cfg, r)


_PRETRAINED: dict = {}


def start_state(spec: CellSpec, env: Environment, settings: Settings) -> State:
    """Random (seeded) weights, or those weights trained centrally on the server's set (Exp 4).

    The pretrained model depends only on the server's set and the settings, not on the cell, so a
    process computes it once per (init, settings) and reuses it."""
    # drawn on the CPU (the same weights on every device), then put where the run is
    state = {k: v.to(env.device) for k, v in initial_state(settings.model, settings.seed).items()}
    if spec.init == "scratch":
        return state
    data = env.server_eval
    key = (
        spec.init,
        settings.model,
        settings.train,
        settings.pretrain_epochs,
        settings.seed,
        len(data),
        tuple(data.rows[:8].tolist()),
    )
    if key not in _PRETRAINED:
        rng = np.random.default_rng(np.random.SeedSequence([settings.seed, _STREAM_PRETRAIN]))
        _PRETRAINED[key] = local_train(
            env.model, state, data, settings.train, rng, epochs=settings.pretrain_epochs
        ).state
    return {k: v.clone() for k, v in _PRETRAINED[key].items()}


def build_run(
    spec: CellSpec, settings: Settings, data: Datasets, partition: dict | None = None
) -> Run:
    """The run of ``spec``: the backbone's settings, the federation on ``partition`` (default: the
    one :func:`partition_for` deals at ``spec.r`` with ``spec.seed``), its robots drawing
    ``spec.replica``'s training streams."""
    t0 = time.perf_counter()
    settings = settings.with_seed(spec.seed).for_backbone(spec.backbone)
    torch.set_num_threads(settings.torch_threads)
    if settings.device == "cuda" and settings.deterministic:
        deterministic_cuda()
    if partition is None:
        partition = partition_for(data.cornell, settings.partition, spec.r)
    env = build_environment(
        data.cornell,
        partition,
        settings.model,
        settings.train,
        settings.seed,
        spec.scenario,
        data.jacquard,
        settings.distill,
        settings.aux_copies,
        data.heldout,
        settings.device,
        spec.replica,
    )
    return Run(spec, settings, env, time.perf_counter() - t0)


def run_cell(spec: CellSpec, settings: Settings, data: Datasets, progress=None) -> CellResult:
    """Build and run one cell."""
    return build_run(spec, settings, data).execute(progress)
