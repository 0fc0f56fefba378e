"""FOGL on Flower's deployment engine, on loopback: a SuperLink and one SuperNode per robot on
127.0.0.1, with TLS and SuperNode authentication. A deployed FOGL run equals the simulator's
robot-by-robot run of the same cell on the same shards; a SuperNode killed mid-run leaves the
run to finish without it; a SuperNode whose key is not registered is refused. Every process is
stopped by the tests themselves."""

import subprocess
from dataclasses import replace

import pytest
import yaml

from fogl.config import Params
from fogl.deploy import codec
from fogl.deploy.folders import split_for_deployment
from fogl.deploy.keys import write_node_key
from fogl.deploy.loopback import Loopback
from fogl.experiments import CellSpec, Datasets, build_run
from fogl.experiments.run import Run, partition_for
from fogl.experiments.settings import Settings
from fogl.federated.fleet import LocalFleet

from .e2e import DEPLOY_GROUP
from .tiny import PARAMS, TINY, tiny_prepared

pytestmark = [pytest.mark.slow, pytest.mark.deploy, pytest.mark.xdist_group(DEPLOY_GROUP)]

# tiny FOGL runs (the tiny world's models score 0 %, so M holds zeros: the eliminations and
# clusters it leads to are pinned in tests/method, by the same code the server runs here)
# (three robots: every message starts a ClientApp process, a few CPU-seconds each)
RUN = {
    "partition.n_robots": 3,
    "sweep_budget.rounds": 2,
    "compute.torch_threads": 1,
}
# for the killed SuperNode: Step 1 over 4 of 5 rounds, so that it can leave and rejoin in it
LONGER = {**RUN, "sweep_budget.rounds": 5, "fogl.step1_max_share": 0.8}
SPEC = CellSpec("fedavg", 1.0, "fogl")
RUN_SECONDS = 600  # one deployed run, at most


@pytest.fixture(scope="module")
def federation(tmp_path_factory):
    root = tmp_path_factory.mktemp("loopback")
    for name, overrides in (("params.yaml", RUN), ("longer.yaml", LONGER)):
        params = Params.load(PARAMS).with_overrides({**TINY, **overrides})
        (root / name).write_text(yaml.safe_dump(params.data))
    settings = Settings.load(PARAMS, {**TINY, **RUN}, budget="sweep")
    prepared = tiny_prepared()
    run = build_run(SPEC, settings, Datasets(prepared))
    partition = partition_for(prepared, settings.partition, SPEC.r)
    folders = split_for_deployment(root / "data", prepared, partition)
    with Loopback(root / "federation") as fed:
        fed.start_superlink()
        for k, folder in enumerate(folders):
            fed.start_supernode(f"robot-{k}", folder, fed.register(f"robot-{k}"))
        yield fed, root, run, folders
    leftover = subprocess.run(["pgrep", "-f", str(root)], capture_output=True, text=True).stdout
    assert leftover == "", f"processes left running: {leftover}"


def deployed_run(fed, root, name, on_line=None, **config):
    """A deployed run of SPEC with run config ``config``: its result and its log."""
    config = {
        "params": str(root / "params.yaml"),
        "server-data": str(root / "data" / "server"),
        "variant": SPEC.variant,
        "robots": 3,
        "join-timeout": 120.0,
        "round-timeout": 300.0,  # no reply is late here: a late one would change the run
        "out": str(root / name),
        "mlflow": False,
        **config,
    }
    result, log = fed.run(config, RUN_SECONDS, on_line)
    assert result is not None, log[-4000:]
    return result, log


def test_deployed_fogl_equals_the_simulated_run(federation):
    fed, root, run, _ = federation
    deployed, log = deployed_run(fed, root, "same")
    # the simulator asking each robot in turn: the arithmetic each SuperNode does
    local = replace(run.env, fleet=LocalFleet(cohort=False, batched=False))
    simulated = Run(run.spec, run.settings, local).execute()
    assert "deploy: 3 robots: [0, 1, 2]" in log
    assert not any(r["absent"] for r in deployed["fogl"]["step1"]), "a reply came too late"
    # exact on one machine (same kernels, one torch thread); across machines kernels may round
    # differently, and the accuracies then agree to within a few test images
    assert deployed["accuracy"] == simulated.accuracy
    assert [h["mean_loss"] for h in deployed["history"]] == [
        h["mean_loss"] for h in simulated.history
    ]
    for a, b in zip(deployed["fogl"]["step1"], simulated.fogl["step1"]):
        assert (a["matrix"], a["eliminated"], a["labels"]) == (
            b["matrix"],
            {str(k): v for k, v in b["eliminated"].items()},
            b["labels"],
        )
    assert deployed["fogl"]["clusters"] == simulated.fogl["clusters"]


def test_a_supernode_killed_mid_run_is_left_out_and_rejoins(federation):
    fed, root, _, folders = federation
    key = fed.certs / "robot-2"

    def kill_then_restart(line):
        if "deploy: round 2" in line and "robot-2" in fed.supernodes:
            fed.kill("robot-2")  # a machine that dies mid-run
        if "deploy: round 3" in line and "robot-2" not in fed.supernodes:
            fed.start_supernode("robot-2", folders[2], key)  # the same key: the same node

    deployed, log = deployed_run(
        fed,
        root,
        "killed",
        kill_then_restart,
        # the round timeout stays long (replies are slow on a machine busy with other tests: a
        # SuperNode starts a process per message); the killed robot's messages come back as
        # errors once the SuperLink finds its node offline (no heartbeat for a minute)
        params=str(root / "longer.yaml"),
    )
    missing = [h["extra"].get("missing", []) for h in deployed["history"]]
    step1 = deployed["fogl"]["step1_rounds"]
    assert len(missing) == 5 and 2 not in missing[0]  # the run went to its end
    gone = next(t for t, m in enumerate(missing) if 2 in m)  # its update missing from then ...
    back = [t for t in range(gone + 1, step1) if 2 not in missing[t]]
    assert gone < step1 and back, missing  # ... until it trains again in a later Step-1 round
    absent = {r["round"]: r["absent"] for r in deployed["fogl"]["step1"]}
    assert 2 in absent.get(gone, [2])  # absent from M that round (if any report came back)
    assert f"deploy: no {codec.TRAIN} reply from robots [2]" in log


def test_a_supernode_without_a_registered_key_is_refused(federation, tmp_path):
    fed, *_ = federation
    key, _ = write_node_key(tmp_path, "stranger")  # never registered
    stranger = fed.start_supernode("stranger", tmp_path, key, retries=1)
    assert stranger.wait(timeout=120) != 0
    fed.supernodes.pop("stranger")
    log = (fed.logs / "stranger.log").read_text()
    assert "Failed to activate SuperNode" in log
    assert (
        "No SuperNode found with the given public key" in (fed.logs / "superlink.log").read_text()
    )
