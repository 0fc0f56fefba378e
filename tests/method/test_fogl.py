"""FOGL on the tiny world: the invariant (no elimination + one cluster = the base algorithm),
the opaque tokens, accounting, and FOGL-l."""

import numpy as np
import pytest
import torch

from fogl.federated.algorithms import make_strategy
from fogl.federated.environment import Schedule
from fogl.federated.loop import run_rounds
from fogl.federated.messages import state_bytes
from fogl.method.fogl import run_fogl

from ..tiny import fogl_config, tiny_env

NEUTRAL = fogl_config(beta=1e9, bandwidth=1e9, aux_margin=1e9, gamma=1, step1_max_rounds=5)


@pytest.mark.parametrize(
    "algorithm, scenario", [("fedavg", "none"), ("fednova", "none"), ("feddf", "cornell")]
)
def test_no_elimination_and_one_cluster_is_the_base_algorithm(algorithm, scenario):
    env, s0 = tiny_env(scenario=scenario)
    base = run_rounds(make_strategy(algorithm), env, s0, Schedule(4))
    env, s0 = tiny_env(scenario=scenario)
    fogl = run_fogl(make_strategy(algorithm), NEUTRAL, env, s0, Schedule(4))
    assert fogl.step1_rounds == 2 and len(fogl.clusters) == 1 and fogl.eliminated == []
    assert [h.accuracy for h in fogl.history] == [h.accuracy for h in base.history]
    for k in base.state:
        assert torch.equal(fogl.cluster_states[0][k], base.state[k]), k


def test_tokens_are_fresh_and_anonymous():
    env, s0 = tiny_env()
    res = run_fogl(make_strategy("fedavg"), NEUTRAL, env, s0, Schedule(3))
    tokens = [r.tokens for r in res.step1]
    assert all(len(t) == len(env.robots) == len(set(t)) for t in tokens)
    assert not set(tokens[0]) & set(tokens[1])
    for t in tokens:
        for token in t:
            assert all(str(r.id) != token for r in env.robots) and len(token) == 16
    # the matrix is indexed by robot, whatever order the models were sent in
    m = np.array(res.step1[0].matrix)
    assert m.shape == (4, 4) and (0 <= m).all() and (m <= 100).all()


def test_cross_evaluation_bytes():
    env, s0 = tiny_env()
    res = run_fogl(make_strategy("fedavg"), NEUTRAL, env, s0, Schedule(3))
    per_model = state_bytes(res.global_state)
    n = len(env.robots)
    step1 = res.history[0]
    assert step1.bytes_down == n * per_model + n * n * per_model
    assert step1.bytes_up == n * per_model + n * n * 4
    step2 = res.history[-1]
    assert step2.bytes_down == n * per_model  # no cross-evaluation in Step 2


def test_fogl_light_sends_no_models_to_robots():
    env, s0 = tiny_env(scenario="cornell")
    cfg = fogl_config(
        light=True, beta=10, bandwidth=1e9, aux_margin=1e9, gamma=1, step1_max_rounds=3
    )
    res = run_fogl(make_strategy("fedavg"), cfg, env, s0, Schedule(3))
    per_model = state_bytes(res.global_state)
    assert all(h.bytes_down == len(env.robots) * per_model for h in res.history)
    assert res.step1[0].matrix is None and len(res.step1[0].aux_profile) == 4


def test_fogl_light_needs_server_data():
    env, s0 = tiny_env()
    with pytest.raises(ValueError, match="FOGL-l needs an auxiliary set"):
        run_fogl(make_strategy("fedavg"), fogl_config(light=True), env, s0, Schedule(2))


def test_clusters_and_eliminations_partition_the_robots():
    env, s0 = tiny_env()
    cfg = fogl_config(beta=0.0, bandwidth=5.0, gamma=2, step1_max_rounds=3)
    res = run_fogl(make_strategy("fedavg"), cfg, env, s0, Schedule(4))
    members = sorted(r for c in res.clusters for r in c)
    assert sorted(members + res.eliminated) == sorted(
        r.id for r in env.robots
    ) or res.eliminated == sorted(r.id for r in env.robots)
    assert len(res.history) == 4 and res.history[-1].accuracy is not None


@pytest.mark.parametrize("views", [1, 3, 8])
def test_batched_cross_evaluation_equals_asking_each_robot(views):
    from fogl.federated.fleet import evaluate_on_robots
    from fogl.federated.messages import EvaluationRequest

    env, s0 = tiny_env()
    updates = [r.train(env.model, s0, 0) for r in env.robots]
    request = EvaluationRequest({f"t{k}": u.state for k, u in enumerate(updates)}, views)
    loop = evaluate_on_robots(env.model, env.robots, request, batched=False)
    fast = evaluate_on_robots(env.model, env.robots, request, batched=True)
    assert [r.robot for r in loop] == [r.robot for r in fast]
    for a, b in zip(loop, fast):
        assert a.accuracy == pytest.approx(b.accuracy)


def test_views_score_every_view_of_every_validation_image():
    from fogl.federated.evaluation import correct_from_outputs, raw_outputs
    from fogl.federated.messages import EvaluationRequest

    env, s0 = tiny_env()
    robot = env.robots[0]
    report = robot.evaluate(env.model, EvaluationRequest({"t": s0}, 4))
    flags = [
        correct_from_outputs(env.model, raw_outputs(env.model, s0, v.inputs), v)
        for v in [robot.validation.views(4)]
    ][0]
    assert len(flags) == 4 * len(robot.validation)
    assert report.accuracy["t"] == pytest.approx(100.0 * flags.mean())


def test_step1_records_the_bandwidth_it_clustered_with():
    env, s0 = tiny_env()
    fixed = run_fogl(
        make_strategy("fedavg"), fogl_config(gamma=1, bandwidth=7.0), env, s0, Schedule(3)
    )
    assert [r.bandwidth for r in fixed.step1] == [7.0, 7.0]
    assert [h.extra["bandwidth"] for h in fixed.history[:2]] == [7.0, 7.0]


def test_when_the_cap_ends_step1_step2_drops_the_robots_eliminated_in_most_rounds():
    from fogl.method.fogl import CrossEvaluation, Step1Round

    env, _ = tiny_env()
    hook = CrossEvaluation(fogl_config(gamma=3, step1_max_rounds=3, bandwidth=1e9), env)
    # robot 1 eliminated in 2 of 3 rounds, robot 2 in 1 of 3 (the last), robot 3 never
    rounds = [(0, -1, 0, 0), (0, -1, 0, 0), (0, 0, -1, 0)]
    for k, labels in enumerate(rounds):
        hook.stability.observe(labels)
        hook.rounds.append(Step1Round(k, None, None, {}, list(labels)))
    m = np.full((4, 4), 50.0)
    hook._last = ([r.id for r in env.robots], m, None)
    labels, by_rule = hook.final_labels()
    assert not by_rule and labels == [0, -1, 0, 0]
    # the rule firing: the clustering it saw more than gamma times, as it stands
    hook.stability.fired = True
    assert hook.final_labels() == ([0, 0, -1, 0], True)


@pytest.mark.parametrize("light_elimination", [True, False])
def test_fogl_light_eliminates_by_the_server_set_rule_or_not_at_all(light_elimination, monkeypatch):
    from fogl.method.fogl import CrossEvaluation

    def profile(self, updates):  # robot 2's model 40 points below the others on the server set
        overall = np.array([60.0, 60.0, 20.0, 60.0])
        return np.repeat(overall[:, None], len(self.chunks), axis=1), overall

    monkeypatch.setattr(CrossEvaluation, "aux_profile", profile)
    env, s0 = tiny_env(scenario="cornell")
    cfg = fogl_config(light=True, light_elimination=light_elimination, gamma=1)
    res = run_fogl(make_strategy("fedavg"), cfg, env, s0, Schedule(3))
    robot = env.robots[2].id
    if light_elimination:
        assert all(r.eliminated == {robot: -1} for r in res.step1) and res.eliminated == [robot]
    else:
        assert all(r.eliminated == {} for r in res.step1) and res.eliminated == []
