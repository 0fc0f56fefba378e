"""The robot <-> server messages (:mod:`fogl.federated.messages`) as Flower records.

A model travels as an ``ArrayRecord`` (a state dict of CPU tensors, bytes unchanged); counts and
accuracies as a ``MetricRecord``; what a robot needs to know about the run as a ``ConfigRecord``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

import torch
from flwr.app import ArrayRecord, ConfigRecord, MetricRecord, RecordDict

from ..data.augment import AugmentConfig
from ..federated.messages import EvaluationReport, EvaluationRequest, LocalUpdate, State
from ..federated.training import TrainConfig
from ..models import ModelConfig

QUERY, TRAIN, EVALUATE = "query", "train", "evaluate"  # the message types a robot answers


@dataclass(frozen=True)
class RobotSettings:
    """What a robot needs to know about the run: the model, its local training, the seed (its
    batches and augmentation draws derive from it) and its torch threads."""

    model: ModelConfig
    train: TrainConfig
    seed: int
    torch_threads: int


def run_config(settings) -> dict:
    """What every request tells a robot (from the server's :class:`Settings`), as plain values:
    the robot builds exactly the model and training the server runs."""
    return {
        "model": json.dumps(asdict(settings.model)),
        "train": json.dumps(asdict(settings.train)),
        "seed": settings.seed,
        "torch_threads": settings.torch_threads,
    }


def run_settings(config) -> RobotSettings:
    """A request's ``config`` (:func:`run_config`) back as settings."""
    train = json.loads(config["train"])
    return RobotSettings(
        ModelConfig(**json.loads(config["model"])),
        TrainConfig(**{**train, "augment": AugmentConfig(**train["augment"])}),
        int(config["seed"]),
        int(config["torch_threads"]),
    )


def state_record(state: State) -> ArrayRecord:
    return ArrayRecord({k: v.detach().cpu() for k, v in state.items()})


def record_state(record: ArrayRecord, device: torch.device | str = "cpu") -> State:
    return {k: v.to(device) for k, v in record.to_torch_state_dict().items()}


def train_request(state: State, run: dict, round_idx: int, prox_mu: float) -> RecordDict:
    """Server -> robot: train ``state`` in round ``round_idx`` (``run``: :func:`run_config`)."""
    config = ConfigRecord({**run, "round": round_idx, "prox_mu": float(prox_mu)})
    return RecordDict({"state": state_record(state), "config": config})


def update_reply(update: LocalUpdate) -> RecordDict:
    metrics = MetricRecord(
        {
            "robot": update.robot,
            "n_samples": update.n_samples,
            "n_steps": update.n_steps,
            "normalizer": float(update.normalizer),
            "mean_loss": float(update.mean_loss),
        }
    )
    return RecordDict({"state": state_record(update.state), "metrics": metrics})


def reply_update(content: RecordDict, device: torch.device | str = "cpu") -> LocalUpdate:
    m = content["metrics"]
    return LocalUpdate(
        int(m["robot"]),
        record_state(content["state"], device),
        int(m["n_samples"]),
        int(m["n_steps"]),
        float(m["normalizer"]),
        float(m["mean_loss"]),
    )


def evaluation_request(request: EvaluationRequest, run: dict) -> RecordDict:
    """Server -> robot: score each model (under its opaque token) on ``request.views`` views."""
    content = {f"model-{token}": state_record(s) for token, s in request.models.items()}
    content["config"] = ConfigRecord({**run, "views": request.views})
    return RecordDict(content)


def request_models(content: RecordDict, device: torch.device | str = "cpu") -> EvaluationRequest:
    models = {
        key.removeprefix("model-"): record_state(record, device)
        for key, record in content.array_records.items()
    }
    return EvaluationRequest(models, int(content["config"]["views"]))


def report_reply(report: EvaluationReport) -> RecordDict:
    metrics = {f"acc-{token}": float(acc) for token, acc in report.accuracy.items()}
    return RecordDict({"metrics": MetricRecord({"robot": report.robot, **metrics})})


def reply_report(content: RecordDict) -> EvaluationReport:
    m = content["metrics"]
    accuracy = {k.removeprefix("acc-"): float(v) for k, v in m.items() if k.startswith("acc-")}
    return EvaluationReport(int(m["robot"]), accuracy)
