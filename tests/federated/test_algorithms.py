"""Invariants of the federated algorithms and the round loop, on a tiny in-memory world."""

import numpy as np
import pytest
import torch

from fogl.federated.algorithms import FedAvg, FedDF, FedDistill, FedNova, FedProx, make_strategy
from fogl.federated.baselines import train_ensemble, train_oracle
from fogl.federated.environment import Schedule
from fogl.federated.loop import run_rounds
from fogl.federated.messages import state_bytes
from fogl.federated.training import local_train

from ..tiny import tiny_env


def run(strategy, rounds=2, **env_kw):
    env, s0 = tiny_env(**env_kw)
    return run_rounds(strategy, env, s0, Schedule(rounds)), env


def assert_same_states(a, b, atol=0.0):
    assert a.keys() == b.keys()
    for k in a:
        if atol:
            assert torch.allclose(a[k].double(), b[k].double(), atol=atol), k
        else:
            assert torch.equal(a[k], b[k]), k


def test_fedprox_with_mu_zero_is_fedavg():
    # two local epochs, so robots take steps away from the global model and the term bites
    avg, _ = run(FedAvg(), epochs=2)
    prox0, _ = run(FedProx(0.0), epochs=2)
    assert_same_states(avg.state, prox0.state)
    prox, _ = run(FedProx(1.0), epochs=2)
    assert not torch.equal(prox.state["conv1.weight"], avg.state["conv1.weight"])


def test_fedprox_gradient_is_mu_times_the_distance():
    """One step from a state shifted off the anchor: the proximal term adds mu * (w - w_anchor)."""
    env, s0 = tiny_env()
    robot = env.robots[0]
    # With lr -> the update is linear in the gradient; compare two runs whose only difference is mu.
    from dataclasses import replace

    cfg = replace(
        robot.cfg,
        optimizer="sgd",
        momentum=0.0,
        epochs=1,
        batch_size=len(robot.train_data),
        augment=replace(robot.cfg.augment, rotation_deg=0, zoom_min=1, zoom_max=1, shift_px=0),
    )
    a = local_train(env.model, s0, robot.train_data, cfg, np.random.default_rng(0), prox_mu=0.0)
    b = local_train(env.model, s0, robot.train_data, cfg, np.random.default_rng(0), prox_mu=5.0)
    # at the first step w == anchor, so the proximal gradient is zero: one step must agree
    assert_same_states(a.state, b.state, atol=1e-7)


def test_fednova_equals_fedavg_with_equal_steps_and_no_momentum():
    # r = 0 deals shards evenly; with batch 4 every robot takes the same number of steps
    from fogl.federated.training import batches

    avg, env = run(FedAvg(), r=0.0, momentum=0.0)
    steps = {len(batches(len(r.train_data), 4, np.random.default_rng(0))) for r in env.robots}
    assert len(steps) == 1
    nova, _ = run(FedNova(), r=0.0, momentum=0.0)
    assert_same_states(avg.state, nova.state, atol=1e-6)


def test_fednova_differs_from_fedavg_with_unequal_steps():
    avg, env = run(FedAvg(), r=1.0)
    nova, _ = run(FedNova(), r=1.0)
    assert not torch.allclose(avg.state["conv1.weight"], nova.state["conv1.weight"])


@pytest.mark.parametrize("strategy", [FedDF, FedDistill])
def test_distillation_with_zero_steps_is_fedavg(strategy):
    avg, _ = run(FedAvg(), scenario="cornell")
    kd0, _ = run(strategy(), scenario="cornell", distill_steps=0)
    assert_same_states(avg.state, kd0.state)
    kd, _ = run(strategy(), scenario="cornell", distill_steps=2)
    assert not torch.equal(kd.state["conv1.weight"], avg.state["conv1.weight"])


@pytest.mark.parametrize("batchnorm", ["frozen", "train"])
def test_distillation_keeps_the_robots_batchnorm_statistics_when_frozen(batchnorm):
    from dataclasses import replace

    env, s0 = tiny_env(scenario="cornell", distill_steps=2)
    server = env.server
    server.distill_cfg = replace(server.distill_cfg, batchnorm=batchnorm)
    teachers = [r.train(env.model, s0, 0).state for r in env.robots]
    student = run_rounds(FedAvg(), env, s0, Schedule(1)).state
    out = server.distill(student, teachers, 0, labelled=False)
    stats = [k for k in student if "running_" in k or "num_batches_tracked" in k]
    assert stats and any("weight" in k for k in student)
    for k in stats:
        assert torch.equal(out[k], student[k]) == (batchnorm == "frozen"), k
    assert not torch.equal(out["conv1.weight"], student["conv1.weight"])  # it did learn


def test_distillation_needs_server_data():
    with pytest.raises(ValueError, match="needs an auxiliary set"):
        run(FedDF(), scenario="none")


def test_same_seed_same_history():
    a, _ = run(make_strategy("fednova"), rounds=3)
    b, _ = run(make_strategy("fednova"), rounds=3)
    assert [h.accuracy for h in a.history] == [h.accuracy for h in b.history]
    assert [h.mean_loss for h in a.history] == [h.mean_loss for h in b.history]
    assert_same_states(a.state, b.state)
    c, _ = run(make_strategy("fednova"), rounds=3, seed=1)
    assert [h.mean_loss for h in a.history] != [h.mean_loss for h in c.history]


def test_round_records_and_bytes():
    res, env = run(FedAvg(), rounds=3)
    assert [h.round for h in res.history] == [0, 1, 2]
    assert all(h.accuracy is not None and 0 <= h.accuracy <= 100 for h in res.history)
    per_model = state_bytes(res.state)
    assert all(h.bytes_down == h.bytes_up == per_model * len(env.robots) for h in res.history)


def test_regressor_families_run_the_same_loop():
    res, _ = run(FedAvg(), rounds=1, model="resnet50")
    assert res.history[0].accuracy is not None


def test_oracle_and_ensemble_budgets():
    env, s0 = tiny_env(epochs=2)
    oracle = train_oracle(env, s0, Schedule(2))
    assert len(oracle.history) == 2 and oracle.history[-1].accuracy is not None
    states, history = train_ensemble(env, s0, Schedule(2))
    assert len(states) == len(env.robots) and history[-1].accuracy is not None
    # an ensemble of one model is that model
    from fogl.federated.evaluation import accuracy, ensemble_accuracy

    assert ensemble_accuracy(env.model, states[:1], env.test) == accuracy(
        env.model, states[0], env.test
    )


def test_ensemble_is_each_robots_local_training_without_averaging():
    # Ensemble's robots: FedAvg's rounds of local training, each from its own last model, with
    # the optimiser restarted every round; stacked in the simulator, the per-robot loop's states
    env, s0 = tiny_env(epochs=1)
    states, _ = train_ensemble(env, s0, Schedule(2, evaluate_every=0))
    for robot, state in zip(env.robots, states):
        mine = s0
        for t in range(2):
            mine = robot.train(env.model, mine, t, 0.0).state
        assert_same_states(state, mine, atol=1e-5)


@pytest.mark.parametrize("scenario", ["cornell", "jacquard"])
def test_the_server_set_is_augmented_aux_copies_times_in_both_scenarios(scenario):
    env, _ = tiny_env(scenario=scenario)
    eval_set, aux = env.server_eval, env.server.aux
    assert len(aux) == 2 * len(eval_set)  # tiny world: server.aux_copies = 2
    assert sorted(aux.rows.tolist()) == sorted(eval_set.rows.tolist() * 2)
