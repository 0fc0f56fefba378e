"""A model's state through the deployment's records: the same tensors, bytes unchanged, in two
arrays whatever the number of tensors (Flower serves each array as one request)."""

import torch

from fogl.deploy.codec import record_state, state_record
from fogl.models import build_model

from .tiny import model_config


def test_a_state_comes_back_byte_for_byte_from_two_arrays():
    state = build_model(model_config("grconvnet", 16, channel_size=4)).state_dict()
    state["half"] = torch.randn(3, 2).to(torch.bfloat16)  # any dtype, any order
    state["step"] = torch.tensor(7)  # 0-d int64, as BatchNorm's counters
    record = state_record(state)
    assert sorted(record) == ["data", "layout"] and len(state) > 100
    assert record["data"].numpy().nbytes == sum(
        t.numel() * t.element_size() for t in state.values()
    )
    back = record_state(record)
    assert list(back) == list(state)
    for key, tensor in state.items():
        assert back[key].dtype == tensor.dtype and back[key].shape == tensor.shape
        assert torch.equal(back[key], tensor), key
