"""The robot, as a Flower ClientApp: one SuperNode per robot, whose node config names the robot's
data folder (``data=...``, :mod:`fogl.deploy.folders`). It trains and scores with the same
:class:`fogl.federated.robot.Robot` the simulator uses, and no image leaves it: replies carry
models, counts and accuracies only.

Every request carries the run's model and training settings (:func:`fogl.deploy.codec.run_config`),
so the robot trains exactly what the server runs. It computes on its own GPU where it has one.
"""

from __future__ import annotations

import torch
from flwr.app import ConfigRecord, Context, Message, MetricRecord, RecordDict
from flwr.clientapp import ClientApp

from ..compute import resolve_device
from ..models import build_model
from . import codec
from .folders import load_robot

app = ClientApp()


def _robot(msg: Message, context: Context):
    settings = codec.run_settings(msg.content["config"])
    torch.set_num_threads(settings.torch_threads)
    device = resolve_device("auto")
    robot = load_robot(context.node_config["data"], settings.train, settings.seed, device)
    return robot, build_model(settings.model).to(device)


@app.query()
def query(msg: Message, context: Context) -> Message:
    """Who this robot is: its id, image counts and dominant category (for the reports)."""
    robot, _ = _robot(msg, context)
    metrics = {"robot": robot.id, "n_train": robot.n_train, "n_validation": robot.n_validation}
    content = RecordDict(
        {"metrics": MetricRecord(metrics), "config": ConfigRecord({"dominant": robot.dominant})}
    )
    return Message(content, reply_to=msg)


@app.train()
def train(msg: Message, context: Context) -> Message:
    robot, model = _robot(msg, context)
    config = msg.content["config"]
    state = codec.record_state(msg.content["state"], model_device(model))
    update = robot.train(model, state, int(config["round"]), float(config["prox_mu"]))
    return Message(codec.update_reply(update), reply_to=msg)


@app.evaluate()
def evaluate(msg: Message, context: Context) -> Message:
    robot, model = _robot(msg, context)
    request = codec.request_models(msg.content, model_device(model))
    return Message(codec.report_reply(robot.evaluate(model, request)), reply_to=msg)


def model_device(model) -> torch.device:
    return next(model.parameters()).device
