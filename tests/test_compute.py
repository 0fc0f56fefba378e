"""The compute device: its param, and a cell's tensors all on it (the CPU here; the same run on a
GPU is tests/test_cuda.py's)."""

import os

import pytest
import torch

from fogl.compute import resolve_device
from fogl.errors import ConfigError
from fogl.experiments import CellSpec, Datasets, build_run

from .tiny import tiny_prepared, tiny_settings


def test_auto_is_cuda_only_where_there_is_a_gpu():
    assert resolve_device("auto").type == ("cuda" if torch.cuda.is_available() else "cpu")
    assert resolve_device("cpu") == torch.device("cpu")
    with pytest.raises(ConfigError, match="compute.device = 'tpu'"):
        resolve_device("tpu")


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU")
def test_asking_for_cuda_without_a_gpu_names_the_key():
    with pytest.raises(ConfigError, match="compute.device = 'cuda', but this process sees no"):
        tiny_settings(**{"compute.device": "cuda"})


def test_a_cells_model_data_and_start_state_share_its_device():
    p = tiny_prepared()
    settings = tiny_settings(**{"compute.device": "cpu"})
    run = build_run(CellSpec("fedavg", 0.0, scenario="cornell"), settings, Datasets(p, p))
    env = run.env
    assert settings.device == "cpu" and env.device == torch.device("cpu")
    tensors = [env.test.inputs, env.server_eval.inputs, *run.start.values()]
    tensors += [r.train_data.inputs for r in env.robots] + list(env.model.parameters())
    assert {t.device for t in tensors} == {env.device}


def test_auto_workers_one_per_gpu_else_per_core(monkeypatch):
    from fogl.compute import MAX_CPU_WORKERS, gpu_ids, own_gpu, pool_workers

    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "3,5")
    assert gpu_ids() == ["3", "5"] and pool_workers("auto") == 2
    own_gpu(3)  # the fourth worker: round robin onto the second GPU
    assert gpu_ids() == ["5"]
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "")
    assert pool_workers("auto") == min(len(os.sched_getaffinity(0)), MAX_CPU_WORKERS)
    assert pool_workers(3) == 3
    for bad in (0, True, "two"):
        with pytest.raises(ConfigError, match="compute.workers"):
            pool_workers(bad)
