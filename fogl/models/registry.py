"""Models by name: ``build_model(ModelConfig(name="grconvnet", ...))``."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from .base import GraspModel

MODEL_NAMES = ("grconvnet", "alexnet", "resnet50")


@dataclass(frozen=True)
class ModelConfig:
    """A backbone and its sizes (a budget's ``size_px`` and params.yaml's ``model``, which
    hold the defaults)."""

    name: str  # grconvnet | alexnet | resnet50
    image_size: int  # working resolution (px)
    channel_size: int  # GR-ConvNet width (32 in the paper)
    dropout: float  # GR-ConvNet dropout before the heads
    alexnet_input_px: int  # torchvision's AlexNet needs at least 63 px
    resnet50_input_px: int
    alexnet_hidden: int  # width of AlexNet's two hidden fully connected layers (torchvision: 4096)
    resnet50_width: int  # ResNet-50's bottleneck width per group (torchvision: 64)
    quality_sigma_px: float  # Gaussian sigma on the quality map when decoding
    jaw_ratio: float  # decoded jaw size as a fraction of the opening


def build_model(cfg: ModelConfig) -> GraspModel:
    """The model, in channels-last memory layout (about 20% faster convolutions on CPU)."""
    if cfg.name == "grconvnet":
        from .grconvnet import GRConvNet

        model = GRConvNet(
            cfg.image_size,
            cfg.channel_size,
            cfg.dropout,
            quality_sigma_px=cfg.quality_sigma_px,
            jaw_ratio=cfg.jaw_ratio,
        )
    elif cfg.name in ("alexnet", "resnet50"):
        from .regressors import GraspRegressor

        px = cfg.alexnet_input_px if cfg.name == "alexnet" else cfg.resnet50_input_px
        model = GraspRegressor(
            cfg.name, cfg.image_size, px, cfg.jaw_ratio, cfg.alexnet_hidden, cfg.resnet50_width
        )
    else:
        raise ValueError(f"unknown model {cfg.name!r}; known: {', '.join(MODEL_NAMES)}")
    return model.to(memory_format=torch.channels_last)
