"""The benchmark's FedAvg cell on Flower's simulation engine (flwr[simulation], Message API).

The ClientApp runs *our* robot-side code (`Robot.train`, same data, model, seeds and rounds) and the
ServerApp runs Flower's own FedAvg strategy, so the comparison measures the engines, not the
maths. Run on its own (with the `simulation` extra installed: `pip install -e '.[simulation]'`):

    python benchmarks/flower_cell.py --out reports/benchmark_flower.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CACHE: dict = {}
_RESULT: dict = {}


def _environment():
    """The benchmark's FedAvg cell (the library's build_run), built once per process: the
    ServerApp's and each ClientApp actor's."""
    if "env" not in _CACHE:
        from fogl.experiments import CellSpec, Datasets, build_run
        from fogl.experiments.settings import Settings

        data = Datasets.load(ROOT / "data/prepared/sweep/cornell")
        run = build_run(
            CellSpec("fedavg", float(_CACHE.get("r", 1.0))),
            Settings.load(ROOT / "params.yaml", budget="sweep"),
            data,
        )
        _CACHE["settings"], _CACHE["env"] = run.settings, run.env
    return _CACHE["settings"], _CACHE["env"]


def make_apps(num_rounds: int, initial_state: dict):
    from flwr.app import ArrayRecord, Context, Message, MetricRecord, RecordDict
    from flwr.clientapp import ClientApp
    from flwr.serverapp import Grid, ServerApp
    from flwr.serverapp.strategy import FedAvg

    client_app = ClientApp()

    @client_app.train()
    def train(msg: Message, context: Context):
        settings, env = _environment()
        robot = env.robots[int(context.node_config["partition-id"])]
        state = msg.content["arrays"].to_torch_state_dict()
        server_round = (
            int(msg.content["config"].get("server-round", 1)) if "config" in msg.content else 1
        )
        update = robot.train(env.model, state, server_round - 1)
        reply = RecordDict(
            {
                "arrays": ArrayRecord(update.state),
                "metrics": MetricRecord(
                    {"num-examples": update.n_samples, "train_loss": update.mean_loss}
                ),
            }
        )
        return Message(content=reply, reply_to=msg)

    server_app = ServerApp()

    @server_app.main()
    def main(grid: Grid, context: Context) -> None:
        strategy = FedAvg(fraction_train=1.0, fraction_evaluate=0.0)
        result = strategy.start(
            grid=grid, initial_arrays=ArrayRecord(initial_state), num_rounds=num_rounds
        )
        _RESULT["state"] = result.arrays.to_torch_state_dict()

    return server_app, client_app


def run_flower(r: float = 1.0) -> tuple[float, float]:
    """Seconds (simulation only) and the final global model's test accuracy (%)."""
    from flwr.simulation import run_simulation

    from fogl.federated.environment import initial_state
    from fogl.federated.evaluation import accuracy

    _CACHE["r"] = r
    settings, env = _environment()
    server_app, client_app = make_apps(
        settings.rounds, initial_state(settings.model, settings.seed)
    )
    t0 = time.perf_counter()
    run_simulation(
        server_app=server_app,
        client_app=client_app,
        num_supernodes=len(env.robots),
        backend_config={
            "client_resources": {"num_cpus": 1, "num_gpus": 0.0},
            "init_args": {"num_cpus": 2},
        },
    )
    seconds = time.perf_counter() - t0
    return seconds, accuracy(env.model, _RESULT["state"], env.test)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--r", type=float, default=1.0)
    ap.add_argument("--out", default=str(ROOT / "reports" / "benchmark_flower.json"))
    args = ap.parse_args()
    import flwr

    seconds, acc = run_flower(args.r)
    Path(args.out).write_text(
        json.dumps({"seconds": seconds, "accuracy": acc, "flwr": flwr.__version__}, indent=1) + "\n"
    )
    print(f"flower: {seconds:.1f}s, accuracy {acc:.2f}%")


if __name__ == "__main__":
    main()
