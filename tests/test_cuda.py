"""On a CUDA GPU only: a cell on the GPU agrees with the same cell on the CPU, two GPU runs of it
are identical, and the cohort trained in chunks equals the whole cohort. Skipped, with that reason,
where this process sees no CUDA device."""

import pytest
import torch

from fogl.experiments import CellSpec, Datasets, build_run
from fogl.federated.cohort import train_in_chunks

from .tiny import tiny_env, tiny_prepared, tiny_settings

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here")

SPEC = CellSpec("fedavg", 1.0, "fogl", "cornell")
# tiny cells score few images: allow a few of them to flip between the devices' roundings
TOLERANCE_POINTS = 15.0


def _cell(device: str):
    p = tiny_prepared()
    settings = tiny_settings(**{"compute.device": device, "sweep_budget.rounds": 3})
    return build_run(SPEC, settings, Datasets(p, p)).execute()


def test_a_cell_on_cuda_agrees_with_the_cpu():
    gpu, cpu = _cell("cuda"), _cell("cpu")
    assert abs(gpu.accuracy - cpu.accuracy) <= TOLERANCE_POINTS
    assert all(t.device.type == "cuda" for s in gpu.states for t in s.values())


def test_two_cuda_runs_are_identical():
    a, b = _cell("cuda"), _cell("cuda")
    assert a.accuracy == b.accuracy and a.history == b.history
    for sa, sb in zip(a.states, b.states):
        assert all(torch.equal(sa[k], sb[k]) for k in sa)


def test_the_chunked_cohort_equals_the_whole_cohort_on_cuda():
    env, s0 = tiny_env(optimizer="sgd", momentum=0.9, epochs=2, dropout=0.1, device="cuda")
    starts = [s0] * len(env.robots)
    whole = train_in_chunks(env.model, env.robots, starts, 3, 0.1, chunk=len(env.robots))
    parts = train_in_chunks(env.model, env.robots, starts, 3, 0.1, chunk=1)
    for a, b in zip(whole, parts):
        assert a.n_steps == b.n_steps
        for k, v in a.state.items():
            assert v.device.type == "cuda"
            assert torch.allclose(v.float(), b.state[k].float(), atol=1e-4), k
