"""The robot <-> server messages (:mod:`fogl.federated.messages`) as Flower records.

A model travels as an ``ArrayRecord`` of two arrays: every tensor of its state dict, bytes
unchanged, packed into one buffer, and the layout to unpack it (names, dtypes, shapes). Flower
moves each array as an object of its own, which the SuperLink serves one request at a time, so a
GR-ConvNet state dict of 111 tensors (and a Step-1 request carries the other robots' models)
would cost 111 requests per model. Counts and accuracies travel as a ``MetricRecord``; what a robot
needs to know about the run as a ``ConfigRecord``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

import numpy as np
import torch
from flwr.app import Array, ArrayRecord, ConfigRecord, MetricRecord, RecordDict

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
    """``state`` as one packed buffer and its layout (:func:`record_state` unpacks it)."""
    tensors = [v.detach().cpu().contiguous() for v in state.values()]
    layout = [
        [k, str(t.dtype).removeprefix("torch."), list(t.shape)] for k, t in zip(state, tensors)
    ]
    # (total bytes,) uint8: each tensor's bytes in turn, whatever its dtype
    packed = torch.cat([t.reshape(-1).view(torch.uint8) for t in tensors]).numpy()
    return ArrayRecord(
        {
            "layout": Array(np.frombuffer(json.dumps(layout).encode(), np.uint8)),
            "data": Array(packed),
        }
    )


def record_state(record: ArrayRecord, device: torch.device | str = "cpu") -> State:
    layout = json.loads(record["layout"].numpy().tobytes())
    data = torch.from_numpy(record["data"].numpy())
    state, offset = {}, 0
    for key, dtype, shape in layout:
        dtype = getattr(torch, dtype)
        n = math.prod(shape) * torch.empty(0, dtype=dtype).element_size()
        # (a copy: a view of another dtype must start at a multiple of its element size)
        state[key] = data[offset : offset + n].clone().view(dtype).reshape(shape).to(device)
        offset += n
    return state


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
