"""The stacked cohort trainer equals the per-robot loop (up to float rounding)."""

from dataclasses import replace

import pytest
import torch

from fogl.federated import cohort as cohort_module
from fogl.federated.algorithms import make_strategy
from fogl.federated.cohort import can_train_together, train_cohort, train_in_chunks
from fogl.federated.environment import Schedule
from fogl.federated.fleet import LocalFleet
from fogl.federated.loop import run_rounds

from ..tiny import tiny_env


def compare(a, b, atol):
    for k in a:
        if a[k].is_floating_point():
            assert torch.allclose(a[k], b[k], atol=atol, rtol=1e-4), (k, (a[k] - b[k]).abs().max())
        else:
            assert torch.equal(a[k], b[k]), k


def batch_stat_outputs(env, state):
    env.model.load_state_dict(state)
    env.model.train()
    with torch.no_grad():
        return env.model(env.test.inputs)


@pytest.mark.parametrize(
    "optimizer, momentum, mu",
    [("sgd", 0.9, 0.0), ("sgd", 0.0, 0.0), ("adam", 0.0, 0.0), ("sgd", 0.9, 0.5)],
)
def test_cohort_matches_the_loop(optimizer, momentum, mu):
    env, s0 = tiny_env(optimizer=optimizer, momentum=momentum, epochs=2, r=1.0)
    assert can_train_together(env.model, env.robots, env.robots[0].cfg)
    assert len({len(r.train_data) for r in env.robots}) > 1  # unequal robots: the stack shrinks
    loop = [r.train(env.model, s0, 3, mu) for r in env.robots]
    fast = train_cohort(env.model, env.robots, s0, 3, mu)
    for a, b in zip(loop, fast):
        assert (a.robot, a.n_samples, a.n_steps) == (b.robot, b.n_samples, b.n_steps)
        assert a.normalizer == b.normalizer
        assert a.mean_loss == pytest.approx(b.mean_loss, rel=1e-4 if optimizer == "sgd" else 1e-3)
        if optimizer == "sgd":
            compare(a.state, b.state, atol=1e-5)
        else:
            # Adam divides by sqrt(v): weights whose gradient is zero up to float noise (biases
            # before BatchNorm, dead ReLU units) take full-size steps of noise-given sign, in
            # both engines alike, so weights and outputs drift apart by O(lr) per step. The
            # exact logic is pinned by the SGD cases; here the loss path agrees to 1e-4 (above)
            # and the outputs stay within a few learning-rate steps of each other.
            oa, ob = batch_stat_outputs(env, a.state), batch_stat_outputs(env, b.state)
            assert torch.allclose(oa, ob, atol=a.n_steps * env.robots[0].cfg.lr), (
                (oa - ob).abs().max()
            )


def test_cohort_with_dropout_draws_the_loops_masks():
    """Each robot's dropout masks come from its own generator, seeded as the loop seeds torch's:
    the same masks (dropout at 0.3 moves the loss by ~20 %, so other masks would show)."""
    env, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=2, r=1.0, dropout=0.3)
    assert can_train_together(env.model, env.robots, env.robots[0].cfg)
    loop = [r.train(env.model, s0, 3, 0.0) for r in env.robots]
    fast = train_cohort(env.model, env.robots, s0, 3, 0.0)
    for a, b in zip(loop, fast):
        assert a.mean_loss == pytest.approx(b.mean_loss, rel=1e-6)
        compare(a.state, b.state, atol=1e-5)


def test_rounds_agree_with_and_without_the_cohort():
    env, s0 = tiny_env(epochs=1)
    a = run_rounds(
        make_strategy("fednova"), replace(env, fleet=LocalFleet(cohort=False)), s0, Schedule(2)
    )
    b = run_rounds(make_strategy("fednova"), env, s0, Schedule(2))
    compare(a.state, b.state, atol=1e-4)
    assert [h.mean_loss for h in a.history] == pytest.approx(
        [h.mean_loss for h in b.history], rel=1e-4
    )


def test_fallback_cases():
    env, _ = tiny_env(model="resnet50")
    assert not can_train_together(env.model, env.robots, env.robots[0].cfg)


def test_cohort_with_one_start_model_per_robot():
    """FOGL's Step 2 trains every cluster's robots side by side, each from its cluster's model."""
    env, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=1, r=1.0)
    s1 = env.robots[0].train(env.model, s0, 0).state
    starts = [s0, s1, s1, s0]
    loop = [r.train(env.model, s, 5, 0.1) for r, s in zip(env.robots, starts)]
    fast = train_cohort(env.model, env.robots, starts, 5, 0.1)
    for a, b in zip(loop, fast):
        compare(a.state, b.state, atol=1e-5)


def test_bfloat16_cohort_matches_the_bfloat16_loop_and_stays_near_float32():
    """train.precision = bfloat16 runs the same forward pass under CPU autocast on both paths:
    the cohort and the loop agree to bfloat16 rounding, the same seed gives the same result, and
    one round stays close to the float32 round (the weights and optimiser remain float32)."""
    env16, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=1, r=1.0, precision="bfloat16")
    env32, _ = tiny_env(optimizer="sgd", momentum=0.9, epochs=1, r=1.0)
    loop = [r.train(env16.model, s0, 0, 0.0) for r in env16.robots]
    fast = train_cohort(env16.model, env16.robots, s0, 0, 0.0)
    again = train_cohort(env16.model, env16.robots, s0, 0, 0.0)
    full = train_cohort(env32.model, env32.robots, s0, 0, 0.0)
    for a, b, c, d in zip(loop, fast, again, full):
        assert all(v.dtype == s0[k].dtype for k, v in b.state.items())  # nothing stored in bfloat16
        compare(b.state, c.state, atol=0.0)
        assert a.mean_loss == pytest.approx(b.mean_loss, rel=2e-2)
        oa, ob, od = (batch_stat_outputs(env32, u.state) for u in (a, b, d))
        assert torch.allclose(oa, ob, atol=5e-2), (oa - ob).abs().max()
        assert torch.allclose(ob, od, atol=5e-2), (ob - od).abs().max()
        assert not torch.equal(ob, od)  # the setting does change the arithmetic


def test_unknown_precision_is_refused():
    from dataclasses import replace

    from fogl.federated.training import forward_precision

    env, _ = tiny_env()
    with pytest.raises(ValueError, match="precision"):
        forward_precision(replace(env.robots[0].cfg, precision="float16"))


@pytest.mark.parametrize("chunk", [1, 3])
def test_chunked_cohort_matches_the_whole_cohort(chunk):
    """Stacks of a few robots (as a GPU short of memory trains them) give the same updates."""
    env, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=2, r=1.0)
    whole = train_cohort(env.model, env.robots, s0, 3, 0.1)
    parts = train_in_chunks(env.model, env.robots, [s0] * len(env.robots), 3, 0.1, chunk=chunk)
    for a, b in zip(whole, parts):
        assert (a.robot, a.n_steps, a.normalizer) == (b.robot, b.n_steps, b.normalizer)
        assert a.mean_loss == pytest.approx(b.mean_loss, rel=1e-6)
        compare(a.state, b.state, atol=1e-5)


def test_cohort_halves_its_stack_when_memory_runs_out(monkeypatch):
    env, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=1, r=1.0)
    whole = train_cohort(env.model, env.robots, s0, 2, 0.0)
    sizes = []

    def small_device(model, robots, *args):  # a device that holds two robots' stacks at most
        sizes.append(len(robots))
        if len(robots) > 2:
            raise torch.cuda.OutOfMemoryError("CUDA out of memory (simulated)")
        return train_cohort(model, robots, *args)

    monkeypatch.setattr(cohort_module, "train_cohort", small_device)
    starts = [s0] * len(env.robots)
    parts = train_in_chunks(env.model, env.robots, starts, 2, 0.0)
    assert sizes == [4, 2, 2]  # the whole stack fails, then two halves fit
    for a, b in zip(whole, parts):
        compare(a.state, b.state, atol=1e-5)
    sizes.clear()
    train_in_chunks(env.model, env.robots, starts, 2, 0.0)
    assert sizes == [2, 2]  # later rounds start at the size that fit
    with pytest.raises(torch.cuda.OutOfMemoryError):  # a size the caller fixed is not changed
        train_in_chunks(env.model, env.robots, starts, 2, 0.0, chunk=3)
