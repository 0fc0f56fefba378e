"""Known-answer and invariant tests for the aggregation rules."""

import numpy as np
import pytest
import torch

from fogl.federated.aggregation import normalized_average, weighted_average
from fogl.federated.training import fednova_normalizer

from ..tiny import train_config


def states(values):
    return [
        {"w": torch.tensor(v, dtype=torch.float32), "n": torch.tensor(3, dtype=torch.int64)}
        for v in values
    ]


def test_weighted_average_known_answer():
    out = weighted_average(states([[1.0, 2.0], [3.0, 6.0]]), [1, 3])
    assert torch.allclose(out["w"], torch.tensor([2.5, 5.0]))
    assert out["n"].dtype == torch.int64 and int(out["n"]) == 3


def test_weighted_average_equals_plain_loop():
    rng = np.random.default_rng(0)
    ss = [
        {
            "a": torch.tensor(rng.normal(size=(3, 2)), dtype=torch.float32),
            "b": torch.tensor(rng.normal(size=4), dtype=torch.float32),
        }
        for _ in range(5)
    ]
    w = rng.integers(1, 30, 5)
    out = weighted_average(ss, w)
    for key in ("a", "b"):
        loop = sum(float(wi) * s[key].double() for wi, s in zip(w, ss)) / w.sum()
        assert torch.allclose(out[key].double(), loop, atol=1e-6)


def test_average_of_identical_models_is_that_model():
    s = {
        "w": torch.randn(7),
        "bn.running_var": torch.rand(3),
        "bn.num_batches_tracked": torch.tensor(12),
    }
    out = weighted_average([s, s, s], [5, 1, 9])
    for k in s:
        assert torch.equal(out[k], s[k])


def test_batchnorm_buffers_are_weighted_means():
    a = {
        "bn.running_mean": torch.tensor([0.0, 1.0]),
        "bn.running_var": torch.tensor([1.0, 1.0]),
        "bn.num_batches_tracked": torch.tensor(4),
    }
    b = {
        "bn.running_mean": torch.tensor([4.0, 5.0]),
        "bn.running_var": torch.tensor([3.0, 5.0]),
        "bn.num_batches_tracked": torch.tensor(8),
    }
    out = weighted_average([a, b], [3, 1])
    assert torch.allclose(out["bn.running_mean"], torch.tensor([1.0, 2.0]))
    assert torch.allclose(out["bn.running_var"], torch.tensor([1.5, 2.0]))
    assert int(out["bn.num_batches_tracked"]) == 5


def test_fednova_known_answer():
    # w_g = 0; client updates 1 and 4 with a = 1 and 4, weights 1:1.
    # tau_eff = 2.5; direction = 0.5 * (-1/1) + 0.5 * (-4/4) = -1; w = 0 + 2.5 = 2.5
    g = {"w": torch.tensor([0.0])}
    out = normalized_average(
        g, [{"w": torch.tensor([1.0])}, {"w": torch.tensor([4.0])}], [1, 1], [1.0, 4.0], {"w"}
    )
    assert torch.allclose(out["w"], torch.tensor([2.5]))


def test_fednova_with_equal_steps_is_fedavg():
    rng = np.random.default_rng(1)
    g = {
        "w": torch.tensor(rng.normal(size=5), dtype=torch.float32),
        "bn.running_mean": torch.zeros(5),
    }
    ss = [
        {
            "w": torch.tensor(rng.normal(size=5), dtype=torch.float32),
            "bn.running_mean": torch.tensor(rng.normal(size=5), dtype=torch.float32),
        }
        for _ in range(4)
    ]
    w = [3, 5, 2, 7]
    nova = normalized_average(g, ss, w, [6.0] * 4, {"w"})
    avg = weighted_average(ss, w)
    for k in avg:
        assert torch.allclose(nova[k], avg[k], atol=1e-6)


def test_fednova_normalizer_known_values():
    cfg = train_config(
        epochs=1, batch_size=1, optimizer="sgd", lr=0.1, momentum=0.5, weight_decay=0.0
    )
    assert fednova_normalizer(3, cfg) == pytest.approx(1 + 1.5 + 1.75)
    assert (
        fednova_normalizer(
            3,
            train_config(
                epochs=1, batch_size=1, optimizer="sgd", lr=0.1, momentum=0.0, weight_decay=0.0
            ),
        )
        == 3.0
    )
    assert (
        fednova_normalizer(
            3,
            train_config(
                epochs=1, batch_size=1, optimizer="adam", lr=0.1, momentum=0.9, weight_decay=0.0
            ),
        )
        == 3.0
    )


def test_fednova_normalizer_matches_torch_momentum_sgd():
    """With a constant gradient g, tau steps of momentum SGD move w by lr * g * a_i."""
    w = torch.zeros(1, requires_grad=True)
    opt = torch.optim.SGD([w], lr=0.1, momentum=0.9)
    for _ in range(7):
        opt.zero_grad()
        w.grad = torch.tensor([1.0])
        opt.step()
    a = fednova_normalizer(
        7,
        train_config(
            epochs=1, batch_size=1, optimizer="sgd", lr=0.1, momentum=0.9, weight_decay=0.0
        ),
    )
    assert float(-w.detach()) == pytest.approx(0.1 * 1.0 * a)


def test_bad_weights():
    with pytest.raises(ValueError, match="positive sum"):
        weighted_average(states([[1.0]]), [0])


def test_batches_cover_every_item_with_equal_sizes():
    from fogl.federated.training import batches

    for n in range(2, 30):
        out = batches(n, 4, np.random.default_rng(n))
        flat = np.concatenate(out).tolist()
        assert set(flat) == set(range(n))
        assert len(out) == max(1, -(-n // 4))
        assert {len(b) for b in out} == {min(n, 4)}
        assert len(flat) - n == (
            len(out) * 4 - n if n > 4 else 0
        )  # the repeats complete the last batch
