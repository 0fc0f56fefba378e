"""The server, as a Flower ServerApp: any base algorithm, and FOGL on top, over robots on other
machines.

It runs the simulator's own code (:meth:`fogl.experiments.run.Run.execute`: the round loop,
FOGL's steps, the strategies, the KD server steps on the server's own data), with a
:class:`FlowerFleet` in place of the in-process robots. A robot is known by the id in its data
folder, never by Flower's node id, and answers with models and numbers only. A robot that fails
or times out is absent from that round (``Message.has_error``, or no reply within
``round-timeout``); a robot that comes back, under a new node id, rejoins at the next round.

Run config (``deploy/pyproject.toml``; ``flwr run deploy <federation> --run-config 'k=v ...'``):
``params`` and ``server-data`` (paths on the server), the cell (``method``, ``variant``, ``r``,
``scenario``, ``backbone``, ``init``, ``seed``), ``robots`` (how many to wait for, at most
``join-timeout`` seconds), ``round-timeout``, ``out`` (a folder for ``result.json``; empty: none)
and ``mlflow`` (log the run like a simulated cell).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from flwr.app import ConfigRecord, Context, Message, RecordDict
from flwr.serverapp import Grid, ServerApp

from ..config import Params
from ..experiments import CellSpec
from ..experiments.run import Run
from ..experiments.settings import Settings
from ..federated.environment import Environment, build_server
from ..io import atomic_dir, write_json
from . import codec
from .folders import load_server_data

app = ServerApp()
PULL_SECONDS = 0.25  # how often the server asks the SuperLink for replies


@dataclass
class RemoteRobot:
    """A robot as the server knows it: what its query reply said."""

    id: int
    n_train: int
    n_validation: int
    dominant: str = ""


class FlowerFleet:
    """The robots behind a Flower grid (:class:`fogl.federated.fleet.Fleet`)."""

    def __init__(self, grid: Grid, run: dict, timeout: float, device="cpu"):
        self.grid, self.run, self.timeout, self.device = grid, run, timeout, device
        self.known: dict[int, RemoteRobot] = {}  # node id -> the robot it said it is
        self.node_of: dict[int, int] = {}  # robot id -> its newest node id

    def _send(self, contents: dict[int, RecordDict], kind: str, group: str) -> list[Message]:
        """``contents`` (node id -> content) as ``kind`` messages; the replies without error that
        came back within the timeout. Unanswered messages expire with it (their TTL). Replies
        are pulled every PULL_SECONDS (Grid.send_and_receive waits 3 s between pulls)."""
        messages = [
            Message(c, dst_node_id=n, message_type=kind, group_id=group, ttl=self.timeout)
            for n, c in contents.items()
        ]
        waiting = set(self.grid.push_messages(messages)) if messages else set()
        replies, end = [], time.monotonic() + self.timeout
        while waiting and time.monotonic() < end:
            time.sleep(PULL_SECONDS)
            new = list(self.grid.pull_messages(waiting))
            waiting -= {m.metadata.reply_to_message_id for m in new}
            replies += new
        replies = [r for r in replies if not r.has_error()]
        answered = {r.metadata.src_node_id for r in replies}
        silent = sorted(self.known[n].id for n in contents if n in self.known and n not in answered)
        if silent:  # an error reply (e.g. its node went offline) or none within the timeout
            print(f"deploy: no {kind} reply from robots {silent}", flush=True)
        return replies

    def refresh(self) -> None:
        """Ask the nodes that have not said who they are (new, restarted under a new id, or
        silent until now)."""
        new = [n for n in self.grid.get_node_ids() if n not in self.known]
        if not new:
            return
        ask = RecordDict({"config": ConfigRecord(self.run)})
        for reply in self._send({n: ask for n in new}, codec.QUERY, "query"):
            m = reply.content["metrics"]
            robot = RemoteRobot(
                int(m["robot"]),
                int(m["n_train"]),
                int(m["n_validation"]),
                str(reply.content["config"]["dominant"]),
            )
            self.known[reply.metadata.src_node_id] = robot
            self.node_of[robot.id] = reply.metadata.src_node_id

    def wait_for(self, n: int, timeout: float) -> list[RemoteRobot]:
        """The robots (in id order) once ``n`` have answered, or all that did by ``timeout``."""
        end = time.monotonic() + timeout
        while True:
            self.refresh()
            robots = {r.id: r for r in self.known.values()}
            if len(robots) >= n or time.monotonic() > end:
                return [robots[k] for k in sorted(robots)]
            time.sleep(1.0)

    def train(self, model, robots, starts, round_idx, prox_mu):
        self.refresh()
        contents = {
            self.node_of[r.id]: codec.train_request(s, self.run, round_idx, prox_mu)
            for r, s in zip(robots, starts)
            if r.id in self.node_of
        }
        replies = self._send(contents, codec.TRAIN, str(round_idx))
        return in_robot_order(robots, [codec.reply_update(r.content, self.device) for r in replies])

    def evaluate(self, model, robots, request):
        content = codec.evaluation_request(request, self.run)
        nodes = {self.node_of[r.id]: content for r in robots if r.id in self.node_of}
        replies = self._send(nodes, codec.EVALUATE, "")
        return in_robot_order(robots, [codec.reply_report(r.content) for r in replies])


def in_robot_order(robots, replies) -> list:
    """``replies`` (each with a ``robot`` id) in the order of ``robots``, one per robot."""
    by_robot = {r.robot: r for r in replies}
    return [by_robot[r.id] for r in robots if r.id in by_robot]


def server_environment(
    settings: Settings, scenario: str, folder: str | Path, robots: list, fleet
) -> Environment:
    """The server's half of a run: its model, its own data, the test images, and the robots as
    ``fleet`` reaches them."""
    test, server_eval = load_server_data(folder, scenario, settings.device)
    model, server = build_server(
        settings.model,
        settings.train,
        settings.seed,
        server_eval,
        settings.distill,
        settings.aux_copies,
        settings.device,
    )
    return Environment(
        model, robots, server, test, settings.seed, server_eval, model_device(model), fleet
    )


def model_device(model):
    return next(model.parameters()).device


def announce_rounds(rounds):
    """The rounds, each announced on the run's log as it starts (``flwr run --stream``)."""
    for t in rounds:
        print(f"deploy: round {t + 1}", flush=True)
        yield t


@app.main()
def main(grid: Grid, context: Context) -> None:
    cfg = context.run_config
    spec = CellSpec(
        str(cfg["method"]),
        float(cfg["r"]),
        str(cfg["variant"]),
        str(cfg["scenario"]),
        backbone=str(cfg["backbone"]),
        init=str(cfg["init"]),
        seed=int(cfg["seed"]),
    )
    if spec.method in ("oracle", "ensemble"):
        raise ValueError(f"method {spec.method!r} pools the robots' data: simulation only")
    params = Params.load(str(cfg["params"]))
    settings = Settings.from_params(params, "sweep").with_seed(spec.seed)
    settings = settings.for_backbone(spec.backbone)
    run = codec.run_config(settings)
    fleet = FlowerFleet(grid, run, float(cfg["round-timeout"]), settings.device)
    robots = fleet.wait_for(int(cfg["robots"]), float(cfg["join-timeout"]))
    print(f"deploy: {len(robots)} robots: {[r.id for r in robots]}", flush=True)
    env = server_environment(settings, spec.scenario, str(cfg["server-data"]), robots, fleet)
    result = Run(spec, settings, env).execute(progress=announce_rounds)
    missing = sum(len(h.get("extra", {}).get("missing", [])) for h in result.history)
    print(
        f"deploy: {spec.run_label}: {result.accuracy:.2f}% in {result.seconds:.0f}s "
        f"({missing} missing replies)",
        flush=True,
    )
    if str(cfg["out"]):
        with atomic_dir(Path(str(cfg["out"]))) as tmp:
            write_json(
                tmp / "result.json",
                result.summary() | {"history": result.history, "fogl": result.fogl},
            )
    if bool(cfg["mlflow"]):
        from ..tracking import init_store, log_cell

        init_store()
        log_cell(result, settings, "deploy")
