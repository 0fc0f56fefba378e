"""Grasp models on 4-channel RGB-D input: GR-ConvNet (generative maps) and AlexNet / ResNet-50
regressors, behind one interface (targets, loss, raw outputs, decoding) and a registry by name."""

from .base import GraspModel
from .registry import MODEL_NAMES, ModelConfig, build_model

__all__ = ["GraspModel", "MODEL_NAMES", "ModelConfig", "build_model"]
