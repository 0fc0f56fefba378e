"""The focus experiment (``dvc exp run -S r=0.75``): the base algorithm X and FOGL-X on the
top-level params at the study budget, once per seed of it, split into stages (baseline; Step 1
-> Step 2 -> ensemble evaluation) so each hands the next a file per seed (``<stage
output>/seed-<s>``). Every focus stage rebuilds the same run with :func:`focus_run`."""

from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path

import torch

from ..compute import pool_workers
from ..config import Params, non_iid_ratio
from ..data.prepared import PreparedRoot
from ..errors import DataError
from ..federated.algorithms import ALGORITHMS
from ..federated.environment import SCENARIOS
from ..federated.loop import RoundRecord
from ..io import read_json, seed_path, write_json
from ..method.fogl import Step1Outcome, Step1Round
from ..models import MODEL_NAMES
from .run import Datasets, Run, build_run
from .settings import Settings
from .spec import INITS, CellSpec

PREPARED = PreparedRoot.of_budget("study")
SHARDS = Path("data/shards")
VARIANTS = ("fogl", "fogl-l")


def focus_spec(p: Params) -> CellSpec:
    """The focus cell from the top-level params (FOGL-X; the baseline stage drops the variant)."""
    return CellSpec(
        p.get("algorithm", str, choices=tuple(ALGORITHMS)),
        non_iid_ratio(p),
        p.get("variant", str, choices=VARIANTS),
        p.get("scenario", str, choices=SCENARIOS),
        p.get("backbone", str, choices=MODEL_NAMES),
        p.get("init", str, choices=INITS),
    )


def focus_settings(p: Params) -> tuple[CellSpec, Settings]:
    """What a focus stage reads from params.yaml: the focus cell and the simulation settings at
    the study budget."""
    return focus_spec(p), Settings.from_params(p, "study")


def focus_workers(p: Params) -> int:
    """``compute.workers``: the processes a focus stage runs its seeds in."""
    return pool_workers(p.section("compute").get("workers", object), f"{p.source}: compute.workers")


def focus_runs(spec: CellSpec, settings: Settings):
    """The focus run of every seed in ``settings.seeds``, built one at a time."""
    for seed in settings.seeds:
        yield focus_run(replace(spec, seed=seed), settings)


def map_seeds(fn, spec: CellSpec, settings: Settings, workers: int) -> list:
    """``fn(run)`` for the focus run of every seed of ``settings``, in seed order: the seeds side
    by side in ``workers`` processes (one torch thread each, as the table cells run), or one
    after another in this process where there is one worker or one seed. A seed's result does
    not depend on where it ran. ``fn`` must be a module-level function; what it returns comes
    back pickled."""
    seeds = list(settings.seeds)
    if workers <= 1 or len(seeds) <= 1:
        return [fn(run) for run in focus_runs(spec, settings)]
    from .pool import WorkerPool  # the pool's processes, only where they are needed

    tasks = [(fn, replace(spec, seed=seed), settings) for seed in seeds]
    with WorkerPool(min(workers, len(seeds))) as pool:
        out = dict(pool.imap_unordered(_seed_task, tasks))
    return [out[seed] for seed in seeds]


def _seed_task(task: tuple) -> tuple[int, object]:
    fn, spec, settings = task
    return spec.seed, fn(focus_run(spec, settings))


def focus_run(spec: CellSpec, settings: Settings) -> Run:
    """The focus run of ``spec.seed`` on the partition stage's shards for that seed."""
    shards = read_json(seed_path(SHARDS, spec.seed) / "shards.json")
    return build_run(spec, settings, Datasets.load(*PREPARED.folders), shards)


def save_step1(out: Path, step1: Step1Outcome) -> None:
    out.mkdir(parents=True, exist_ok=True)
    torch.save(step1.state, out / "global_model.pt")
    record = {
        "history": [asdict(h) for h in step1.history],
        "rounds": [asdict(r) for r in step1.rounds],
        "labels": step1.labels,
        "by_rule": step1.by_rule,
    }
    write_json(out / "record.json", record)


def load_step1(path: Path) -> Step1Outcome:
    model = path / "global_model.pt"
    if not model.is_file():
        raise DataError(f"{model}: missing (run the step1 stage)")
    record = read_json(path / "record.json")
    return Step1Outcome(
        torch.load(model, weights_only=True),
        [RoundRecord(**h) for h in record["history"]],
        [Step1Round(**r) for r in record["rounds"]],
        record["labels"],
        record["by_rule"],
    )
