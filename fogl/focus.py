"""The focus experiment (``dvc exp run -S r=0.75``): the base algorithm X and FOGL-X on the
top-level params, split into the design card's stages (Step 1 -> Step 2 -> ensemble evaluation)
so each hands the next a file."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import torch

from .cells import CellSpec, model_config, start_state
from .config import Params, Settings
from .data.prepared import load_prepared
from .experiment import Environment, build_environment
from .federated.data import GraspData
from .federated.loop import RoundRecord
from .io import read_json
from .method.fogl import Step1Outcome, Step1Round

CORNELL, JACQUARD, SHARDS = Path("data/prepared/cornell"), Path("data/prepared/jacquard"), Path("data/shards/shards.json")
VARIANTS = ("fogl", "fogl-l")


def focus_spec(p: Params) -> CellSpec:
    from .federated.algorithms import ALGORITHMS

    return CellSpec(
        p.get("algorithm", str, choices=tuple(ALGORITHMS)),
        p.get("r", float, low=0.0, high=1.0),
        p.get("variant", str, choices=VARIANTS),
        p.get("scenario", str, choices=("none", "cornell", "jacquard")),
        p.get("backbone", str),
        p.get("init", str, choices=("scratch", "cornell", "jacquard")),
    )


class Focus:
    """The environment of the focus run, rebuilt identically by every focus stage."""

    def __init__(self, params_path: str | Path = "params.yaml"):
        p = Params.load(params_path)
        self.spec = focus_spec(p)
        self.settings = Settings.from_params(p).for_backbone(self.spec.backbone)
        torch.set_num_threads(self.settings.torch_threads)
        cornell = load_prepared(CORNELL)
        jacquard = load_prepared(JACQUARD) if JACQUARD.exists() else None
        self.partition = read_json(SHARDS)
        s = self.settings
        self.model_cfg = model_config(s, self.spec.backbone)
        self.env: Environment = build_environment(cornell, self.partition, self.model_cfg, s.train, s.seed, self.spec.scenario, jacquard, s.distill, s.aux_copies)
        self.aux_eval = None
        if self.spec.scenario == "cornell":
            self.aux_eval = GraspData.from_prepared(cornell, self.partition["auxiliary"])
        elif self.spec.scenario == "jacquard":
            self.aux_eval = GraspData.from_prepared(jacquard)

    def start_state(self) -> dict:
        return start_state(self.spec, self.env, self.settings, self.model_cfg, self.aux_eval)


def save_step1(out: Path, step1: Step1Outcome) -> None:
    from .io import write_json

    out.mkdir(parents=True, exist_ok=True)
    torch.save(step1.state, out / "global_model.pt")
    write_json(out / "record.json", {"history": [asdict(h) for h in step1.history], "rounds": [asdict(r) for r in step1.rounds]})


def load_step1(path: Path) -> Step1Outcome:
    from .errors import DataError

    model = path / "global_model.pt"
    if not model.is_file():
        raise DataError(f"{model}: missing (run the step1 stage)")
    record = read_json(path / "record.json")
    return Step1Outcome(
        torch.load(model, weights_only=True),
        [RoundRecord(**h) for h in record["history"]],
        [Step1Round(**r) for r in record["rounds"]],
    )
