import numpy as np
import pytest
import torch

from fogl.grasp import grasp_correct, grasps_to_rectangles
from fogl.models import build_model

from ..tiny import model_config


@pytest.mark.parametrize("size", [16, 32, 64])
def test_grconvnet_maps_have_the_input_size(size):
    model = build_model(model_config("grconvnet", size, channel_size=4, dropout=0.1))
    out = model(torch.randn(2, 4, size, size))
    assert out.shape == (2, 4, size, size)


def test_grconvnet_published_layout():
    model = build_model(model_config("grconvnet", 224, channel_size=32))
    assert model.conv1.kernel_size == (9, 9) and model.conv1.in_channels == 4
    assert model.conv2.stride == (2, 2) and model.conv3.stride == (2, 2)
    assert len(model.res) == 5
    assert [type(m).__name__ for m in (model.conv4, model.conv5, model.conv6)] == [
        "ConvTranspose2d"
    ] * 3
    assert model.heads.kernel_size == (2, 2) and model.heads.out_channels == 4
    assert model(torch.randn(1, 4, 224, 224)).shape == (1, 4, 224, 224)


@pytest.mark.parametrize("name", ["alexnet", "resnet50"])
def test_regressors_output_six_values(name):
    model = build_model(model_config(name, 32, alexnet_input_px=64, alexnet_hidden=64))
    model.eval()
    assert model(torch.randn(2, 4, 32, 32)).shape == (2, 6)
    first = model.net.features[0] if name == "alexnet" else model.net.conv1
    assert first.in_channels == 4


def test_resnet50_is_torchvisions_and_its_width_scales_its_bottlenecks():
    default = build_model(model_config("resnet50", 32, resnet50_width=64))  # torchvision's width
    params = sum(p.numel() for p in default.parameters())
    # torchvision's ResNet-50 (25 557 032 parameters), with a 4-channel stem and a 6-value head
    assert params == 25_557_032 - 3 * 64 * 7 * 7 + 4 * 64 * 7 * 7 - 1000 * 2049 + 6 * 2049
    narrow = build_model(model_config("resnet50", 32, resnet50_width=16))
    assert narrow.net.layer1[0].conv1.out_channels == 16  # 64 wide in ResNet-50
    assert narrow.net.layer4[0].conv3.out_channels == 2048  # the block outputs are unchanged
    assert narrow(torch.randn(2, 4, 32, 32)).shape == (2, 6)


RECTS = grasps_to_rectangles(
    np.array([[[14.0, 17.0, 0.4, 9.0, 4.5]], [[20.0, 10.0, -1.2, 7.0, 3.5]]])
)


@pytest.mark.parametrize("name", ["grconvnet", "alexnet", "resnet50"])
def test_decoding_the_targets_of_a_rectangle_gives_that_rectangle(name):
    model = build_model(
        model_config(name, 32, channel_size=4, alexnet_hidden=64, quality_sigma_px=1.0)
    )
    targets = model.targets(RECTS, np.random.default_rng(0))
    decoded = model.decode(targets)
    for pred, gt in zip(decoded, RECTS):
        assert grasp_correct(grasps_to_rectangles(pred), list(gt))
    if name != "grconvnet":  # the vector encoding is exact
        np.testing.assert_allclose(grasps_to_rectangles(decoded), RECTS[:, 0], atol=1e-5)


def test_regressor_targets_pick_a_positive_at_random():
    model = build_model(model_config("resnet50", 32))
    two = np.concatenate([RECTS[0], RECTS[1]])[None]
    picks = {
        tuple(model.targets(two, np.random.default_rng(s)).numpy().round(4)[0]) for s in range(20)
    }
    assert len(picks) == 2


def test_unknown_model():
    with pytest.raises(ValueError, match="unknown model 'vgg'"):
        build_model(model_config("vgg", 32))


def test_losses_are_zero_at_the_target():
    for name in ("grconvnet", "resnet50"):
        model = build_model(model_config(name, 32, channel_size=4))
        t = model.targets(RECTS, np.random.default_rng(0))
        assert float(model.loss(t, t)) == 0.0
        assert float(model.loss(t + 0.1, t)) > 0.0


def test_output_ensemble_of_one_model_is_that_model():
    from fogl.models.ensemble import ensemble_from_states

    cfg = model_config("grconvnet", 16, channel_size=4)
    a, b = build_model(cfg), build_model(cfg)
    x = torch.randn(3, 4, 16, 16)
    one = ensemble_from_states(lambda: build_model(cfg), [a.state_dict()])
    a.eval()
    assert torch.allclose(one(x), a(x), atol=1e-6)
    two = ensemble_from_states(lambda: build_model(cfg), [a.state_dict(), b.state_dict()], [3, 1])
    b.eval()
    assert torch.allclose(two(x), 0.75 * a(x) + 0.25 * b(x), atol=1e-6)


def test_output_ensemble_exports_without_warnings(tmp_path):
    # what mlflow.pytorch.log_model stores (torch.export's pt2 archive), with nothing to warn of
    import warnings

    from fogl.models.ensemble import ensemble_from_states

    cfg = model_config("grconvnet", 16, channel_size=4)
    states = [build_model(cfg).state_dict() for _ in range(3)]
    model = ensemble_from_states(lambda: build_model(cfg), states, [1, 2, 3])
    x = torch.zeros(1, 4, 16, 16)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        torch.export.save(torch.export.export(model, (x,)), tmp_path / "model.pt2")
    loaded = torch.export.load(tmp_path / "model.pt2").module()
    assert torch.allclose(loaded(x), model(x), atol=1e-6)
