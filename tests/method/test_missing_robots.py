"""Robots that do not answer (a dead or slow machine in a deployment): the round goes on with the
replies that arrived, the absent robot is recorded, FOGL leaves it out of M for that round, and
it rejoins at the next round."""

from dataclasses import dataclass, field, replace

import numpy as np
import torch

from fogl.federated.algorithms import make_strategy
from fogl.federated.environment import Schedule
from fogl.federated.fleet import LocalFleet
from fogl.federated.loop import federated_round, run_rounds
from fogl.method.fogl import run_fogl

from ..tiny import fogl_config, tiny_env

NEUTRAL = fogl_config(beta=1e9, bandwidth=1e9, aux_margin=1e9, gamma=1, step1_max_rounds=5)


@dataclass
class FlakyFleet:
    """The simulator's robots, except that in round t the robots in ``no_update[t]`` send no
    update and those in ``no_report[t]`` send no cross-evaluation report."""

    no_update: dict = field(default_factory=dict)
    no_report: dict = field(default_factory=dict)
    inner: LocalFleet = field(default_factory=LocalFleet)
    round: int = -1

    def train(self, model, robots, starts, round_idx, prox_mu):
        self.round = round_idx
        updates = self.inner.train(model, robots, starts, round_idx, prox_mu)
        return [u for u in updates if u.robot not in self.no_update.get(round_idx, ())]

    def evaluate(self, model, robots, request):
        reports = self.inner.evaluate(model, robots, request)
        return [r for r in reports if r.robot not in self.no_report.get(self.round, ())]


def flaky(env, **lost):
    return replace(env, fleet=FlakyFleet(**lost))


def test_a_round_aggregates_the_updates_that_arrived():
    env, s0 = tiny_env()
    strategy = make_strategy("fedavg")
    updates = env.fleet.train(env.model, env.robots, [s0] * 4, 0, 0.0)
    expected = strategy.aggregate(s0, [u for u in updates if u.robot != 2], env.server, 0)
    (state,), loss, down, up, extra = federated_round(
        strategy, flaky(env, no_update={0: {2}}), [env.robots], [s0], 0
    )
    assert extra["missing"] == [2]
    assert loss == np.mean([u.mean_loss for u in updates if u.robot != 2])
    per_model = sum(t.numel() * t.element_size() for t in s0.values())
    assert (down, up) == (4 * per_model, 3 * per_model)  # sent to all four, three came back
    for k in state:
        assert torch.equal(state[k], expected[k]), k


def test_a_group_with_no_replies_keeps_its_model():
    env, s0 = tiny_env()
    other = {k: v + 1 if v.is_floating_point() else v for k, v in s0.items()}
    groups = [env.robots[:2], env.robots[2:]]
    (a, b), *_, extra = federated_round(
        make_strategy("fedavg"), flaky(env, no_update={0: {2, 3}}), groups, [s0, other], 0
    )
    assert extra["missing"] == [2, 3]
    assert all(torch.equal(b[k], other[k]) for k in other)
    assert not all(torch.equal(a[k], s0[k]) for k in s0)


def test_no_missing_key_when_everyone_answers():
    env, s0 = tiny_env()
    res = run_rounds(make_strategy("fedavg"), env, s0, Schedule(2))
    assert all("missing" not in h.extra for h in res.history)


def test_fogl_leaves_a_silent_robot_out_of_m_for_that_round_only():
    env, s0 = tiny_env()
    lost = {"no_update": {0: {1}}, "no_report": {1: {3}}}
    res = run_fogl(make_strategy("fedavg"), NEUTRAL, flaky(env, **lost), s0, Schedule(5))
    r0, r1 = res.step1[0], res.step1[1]
    assert r0.absent == [1] and np.array(r0.matrix).shape == (3, 3)
    assert r0.labels[1] == -1 and r0.slots[1] == -1
    assert r1.absent == [3] and np.array(r1.matrix).shape == (3, 3) and r1.labels[3] == -1
    assert res.history[0].extra["missing"] == [1] and "missing" not in res.history[1].extra
    # back in the next rounds: the rule sees the full clustering twice and ends Step 1
    assert [r.absent for r in res.step1[2:]] == [[], []] and res.step1_by_rule
    assert res.clusters == [[0, 1, 2, 3]] and res.eliminated == []


def test_fogl_runs_to_the_end_when_a_robot_never_answers():
    env, s0 = tiny_env()
    gone = {t: {0} for t in range(4)}
    res = run_fogl(make_strategy("fedavg"), NEUTRAL, flaky(env, no_update=gone), s0, Schedule(4))
    assert all(r.absent == [0] for r in res.step1)
    assert res.eliminated == [0] and [0] not in res.clusters  # no cluster: it sits Step 2 out
    assert len(res.history) == 4 and res.history[-1].accuracy is not None


def test_a_round_without_any_report_is_the_base_algorithms():
    env, s0 = tiny_env()
    silent = {0: {0, 1, 2, 3}}
    res = run_fogl(make_strategy("fedavg"), NEUTRAL, flaky(env, no_report=silent), s0, Schedule(4))
    assert [r.round for r in res.step1][0] == 1  # round 0 left no Step-1 record
    assert len(res.history) == 4


def test_rounds_without_reports_count_towards_the_cap():
    env, s0 = tiny_env()
    cfg = fogl_config(beta=1e9, bandwidth=1e9, gamma=3, step1_max_rounds=3)
    silent = {0: {0, 1, 2, 3}, 1: {0, 1, 2, 3}}
    res = run_fogl(make_strategy("fedavg"), cfg, flaky(env, no_report=silent), s0, Schedule(5))
    assert res.step1_rounds == 3 and [r.round for r in res.step1] == [2]  # Step 2 keeps two
    assert not res.step1_by_rule and len(res.history) == 5
