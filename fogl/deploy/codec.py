"""The robot <-> server messages (:mod:`fogl.federated.messages`) as Flower records.

A model travels as an ``ArrayRecord`` (a state dict of CPU tensors, bytes unchanged); counts and
accuracies as a ``MetricRecord``; what a robot needs to know about the run as a ``ConfigRecord``.
"""

from __future__ import annotations

import torch
import yaml
from flwr.app import ArrayRecord, ConfigRecord, MetricRecord, RecordDict

from ..config import Params
from ..experiments.settings import Settings
from ..federated.messages import EvaluationReport, EvaluationRequest, LocalUpdate, State

QUERY, TRAIN, EVALUATE = "query", "train", "evaluate"  # the message types a robot answers


def run_config(params: Params, seed: int, backbone: str) -> dict:
    """What every request tells a robot about the run: the server's params (as YAML), the seed
    and the backbone, from which the robot builds the same settings as the server."""
    return {"params": yaml.safe_dump(params.data), "seed": seed, "backbone": backbone}


def run_settings(config) -> Settings:
    """The settings a robot trains with, from a request's ``config`` (:func:`run_config`)."""
    params = Params(yaml.safe_load(config["params"]), source="the server's params")
    return (
        Settings.from_params(params)
        .with_seed(int(config["seed"]))
        .for_backbone(str(config["backbone"]))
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
