"""On a CUDA GPU only: a cell on the GPU agrees with the same cell on the CPU, and two GPU runs
of it are identical. Skipped, with that reason, where this process sees no CUDA device."""

import pytest
import torch

from fogl.experiments import CellSpec, Datasets, build_run

from .tiny import tiny_prepared, tiny_settings

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here")

SPEC = CellSpec("fedavg", 1.0, "fogl", "cornell")
# tiny cells score few images: allow a few of them to flip between the devices' roundings
TOLERANCE_POINTS = 15.0


def _cell(device: str):
    p = tiny_prepared()
    settings = tiny_settings(**{"compute.device": device, "train.rounds": 3})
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
