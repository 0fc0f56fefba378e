"""A whole deployment on this machine against the simulator, on the same cell: the SuperLink and
one SuperNode per robot on 127.0.0.1 (TLS, SuperNode keys), ``flwr run`` of the cell, then the
simulator's run of it robot by robot (the arithmetic each SuperNode does) and with the stacked
cohort (the pipeline's). Writes reports/deploy_loopback.md: the wall times, the deployment's
overhead, and whether the runs agree.

    python tools/deploy_loopback.py            # FOGL-FedAvg at r = 1 (after `dvc repro prepare`)
    python tools/deploy_loopback.py --variant none --rounds 2
    python tools/deploy_loopback.py --robots 8   # fewer SuperNodes than the default 20

Each message starts a ClientApp process, which must claim its task within 30 s (Flower's
heartbeat interval). On 2 cores the default 20 SuperNodes run (about 26 min in all), with the
environment byte-compiled (`make install`): where every process compiles torch anew on import,
20 of them starting at once take longer, and their tasks expire and start over.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fogl.config import Params  # noqa: E402
from fogl.data.prepared import PreparedRoot  # noqa: E402
from fogl.deploy.folders import split_for_deployment  # noqa: E402
from fogl.deploy.loopback import Loopback  # noqa: E402
from fogl.experiments import CellSpec, Datasets, build_run  # noqa: E402
from fogl.experiments.run import Run, partition_for  # noqa: E402
from fogl.experiments.settings import Settings  # noqa: E402
from fogl.federated.fleet import LocalFleet  # noqa: E402
from fogl.reporting.measurement import machine  # noqa: E402

OUT = ROOT / "reports" / "deploy_loopback.md"


def deployed(fed: Loopback, config: dict, out: Path, timeout: float) -> tuple[dict, float]:
    def show(line: str) -> None:
        if line.startswith("deploy:"):
            print(line.rstrip(), flush=True)

    t0 = time.perf_counter()
    result, _ = fed.run({**config, "out": str(out)}, timeout, show)
    if result is None:
        sys.exit(f"deploy_loopback: no result in {timeout:.0f} s; logs in {fed.logs}")
    return result, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--method", default="fedavg")
    ap.add_argument("--variant", default="fogl")
    ap.add_argument("--r", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rounds", type=int, help="sweep_budget.rounds (default: params.yaml's)")
    ap.add_argument("--robots", type=int, help="partition.n_robots (default: params.yaml's)")
    ap.add_argument("--timeout", type=float, default=3600.0)
    args = ap.parse_args()
    overrides = {"compute.torch_threads": 1}
    if args.rounds:
        overrides |= {"sweep_budget.rounds": args.rounds}
    if args.robots:
        overrides |= {"partition.n_robots": args.robots}
    params = Params.load(ROOT / "params.yaml").with_overrides(overrides)
    settings = Settings.from_params(params, "sweep")
    spec = CellSpec(args.method, args.r, args.variant, seed=args.seed)
    prepared = PreparedRoot(ROOT / PreparedRoot.of_budget("sweep").path)
    data = Datasets.load(prepared.cornell, None, prepared.heldout)
    run = build_run(spec, settings, data)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "params.yaml").write_text(yaml.safe_dump(params.data))
        partition = partition_for(data.cornell, run.settings.partition, spec.r)
        folders = split_for_deployment(tmp / "data", data.cornell, partition, data.heldout)
        config = {
            "params": str(tmp / "params.yaml"),
            "server-data": str(tmp / "data/server"),
            "method": spec.method,
            "variant": spec.variant,
            "r": spec.r,
            "seed": spec.seed,
            "robots": len(folders),
            "mlflow": False,
        }
        with Loopback(tmp / "federation") as fed:
            fed.start_superlink()
            for k, folder in enumerate(folders):
                fed.start_supernode(f"robot-{k}", folder, fed.register(f"robot-{k}"))
            result, deployed_s = deployed(fed, config, tmp / "out", args.timeout)
    times, same = {}, {}
    for name, fleet in (("robot by robot", LocalFleet(False, False)), ("cohort", LocalFleet())):
        t0 = time.perf_counter()
        sim = Run(run.spec, run.settings, replace(run.env, fleet=fleet)).execute()
        times[name] = time.perf_counter() - t0
        same[name] = (
            [h["mean_loss"] for h in result["history"]] == [h["mean_loss"] for h in sim.history],
            abs(result["accuracy"] - sim.accuracy),
        )
    write_report(spec, len(folders), result, deployed_s, times, same)


def write_report(spec, robots, result, deployed_s, times, same) -> None:
    base = times["robot by robot"]
    # a query, a train request each round and an evaluation request each Step-1 round, per robot
    step1 = (result.get("fogl") or {}).get("step1_rounds", 0)
    messages = robots * (1 + len(result["history"]) + step1)
    lines = [
        "# A deployment on loopback against the simulator",
        "",
        f"`python {' '.join(sys.argv)}` on {machine()}; cell `{spec.run_label}`, "
        f"{robots} robots, {len(result['history'])} rounds; the SuperLink, one SuperNode per "
        "robot, TLS and SuperNode keys on 127.0.0.1.",
        "",
        "| run | wall time (s) | vs robot by robot | same losses | accuracy gap (points) |",
        "|---|---|---|---|---|",
        f"| deployed (`flwr run`) | {deployed_s:.0f} | {deployed_s / base:.2f}x | | |",
    ]
    for name, t in times.items():
        match, gap = same[name]
        lines.append(f"| simulator, {name} | {t:.0f} | {t / base:.2f}x | {match} | {gap:.2f} |")
    lines += [
        "",
        f"Deployment overhead against the simulator's robot-by-robot run: "
        f"**{100 * (deployed_s / base - 1):.0f} %** (goal: at most 20 %). The deployed wall time "
        "includes starting the run and every ClientApp process Flower starts per message: "
        f"{messages} messages, {(deployed_s - base) / messages:.2f} s of overhead each on this "
        "machine, where all robots share its cores (on robots of their own, each pays only for "
        "its own messages).",
        "",
    ]
    OUT.write_text("\n".join(lines))
    print(f"deploy_loopback: deployed {deployed_s:.0f} s, simulator {base:.0f} s -> {OUT}")


if __name__ == "__main__":
    main()
