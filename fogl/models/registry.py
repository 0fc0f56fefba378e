"""Models by name: ``build_model(ModelConfig(name="grconvnet", ...))``."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from .base import GraspModel

MODEL_NAMES = ("grconvnet", "alexnet", "resnet50")


@dataclass(frozen=True)
class ModelConfig:
    name: str
    image_size: int
    channel_size: int = 32  # GR-ConvNet width (32 in the paper)
    dropout: float = 0.0  # GR-ConvNet dropout before the heads
    alexnet_input_px: int = 64  # torchvision's AlexNet needs at least 63 px
    resnet50_input_px: int = 32
    alexnet_hidden: int = 4096  # width of AlexNet's two hidden fully connected layers (torchvision: 4096)
    quality_sigma_px: float = 1.0  # Gaussian sigma on the quality map when decoding
    jaw_ratio: float = 0.5  # decoded jaw size as a fraction of the opening


def build_model(cfg: ModelConfig) -> GraspModel:
    """The model, in channels-last memory layout (about 20% faster convolutions on CPU)."""
    if cfg.name == "grconvnet":
        from .grconvnet import GRConvNet

        model = GRConvNet(cfg.image_size, cfg.channel_size, cfg.dropout, quality_sigma_px=cfg.quality_sigma_px, jaw_ratio=cfg.jaw_ratio)
    elif cfg.name in ("alexnet", "resnet50"):
        from .regressors import GraspRegressor

        px = cfg.alexnet_input_px if cfg.name == "alexnet" else cfg.resnet50_input_px
        model = GraspRegressor(cfg.name, cfg.image_size, px, cfg.jaw_ratio, cfg.alexnet_hidden)
    else:
        raise ValueError(f"unknown model {cfg.name!r}; known: {', '.join(MODEL_NAMES)}")
    return model.to(memory_format=torch.channels_last)
