import torch

from fogl.federated.evaluation import ensemble_outputs, many_outputs, raw_outputs

from ..tiny import tiny_env


def test_stacked_evaluation_equals_one_model_at_a_time():
    env, s0 = tiny_env()
    states = [r.train(env.model, s0, 0).state for r in env.robots]
    stacked = many_outputs(env.model, states, env.test.inputs)
    for state, out in zip(states, stacked):
        assert torch.allclose(out, raw_outputs(env.model, state, env.test.inputs), atol=1e-5)
    mean = ensemble_outputs(env.model, states, env.test.inputs, [1, 2, 3, 4])
    loop = sum(
        w * raw_outputs(env.model, s, env.test.inputs) for w, s in zip([0.1, 0.2, 0.3, 0.4], states)
    )
    assert torch.allclose(mean, loop, atol=1e-5)
