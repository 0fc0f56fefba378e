"""The focus experiment (``dvc exp run -S r=0.75``): the base algorithm X and FOGL-X on the
top-level params, once per seed, split into stages (baseline; Step 1 -> Step 2 -> ensemble
evaluation) so each hands the next a file per seed (``<stage output>/seed-<s>``). Every focus
stage rebuilds the same run with :func:`focus_run`."""

from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path

import torch

from ..config import Params, non_iid_ratio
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

CORNELL, JACQUARD = Path("data/prepared/cornell"), Path("data/prepared/jacquard")
HELDOUT = Path("data/prepared/cornell-heldout")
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
    """What a focus stage reads from params.yaml: the focus cell and the simulation settings."""
    return focus_spec(p), Settings.from_params(p)


def focus_runs(spec: CellSpec, settings: Settings):
    """The focus run of every seed in ``settings.seeds``, built one at a time."""
    for seed in settings.seeds:
        yield focus_run(replace(spec, seed=seed), settings)


def focus_run(spec: CellSpec, settings: Settings) -> Run:
    """The focus run of ``spec.seed`` on the partition stage's shards for that seed."""
    shards = read_json(seed_path(SHARDS, spec.seed) / "shards.json")
    return build_run(spec, settings, Datasets.load(CORNELL, JACQUARD, HELDOUT), shards)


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
