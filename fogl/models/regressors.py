"""AlexNet and ResNet-50 (torchvision's definitions, randomly initialised, never downloaded) as
direct regressors of one grasp per image.

Output vector ``(x / S, y / S, cos 2theta, sin 2theta, opening / S, jaw / S)`` for an ``S x S``
image. Training picks one positive rectangle per image at random each time it is drawn (the
classic direct-regression setting, Redmon and Angelova 2015). torchvision's AlexNet needs at least
63 px, so inputs are resized to ``input_px`` inside the model. ``alexnet_hidden`` narrows AlexNet's
two 4096-unit fully connected layers (the default scale uses 512; the paper-scale preset 4096).
``resnet50_width`` is ResNet-50's bottleneck width per group (torchvision's ``width_per_group``,
64 in ResNet-50 and by default; narrower only for quick test runs: 16 has a quarter of the
parameters).
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from ..grasp import rectangles_to_grasps
from .base import GraspModel

OUTPUTS = 6


def _four_channel(conv: nn.Conv2d) -> nn.Conv2d:
    return nn.Conv2d(
        4,
        conv.out_channels,
        conv.kernel_size,
        conv.stride,
        conv.padding,
        bias=conv.bias is not None,
    )


class GraspRegressor(GraspModel):
    def __init__(
        self,
        backbone: str,
        image_size: int,
        input_px: int,
        jaw_ratio: float = 0.5,
        alexnet_hidden: int = 4096,
        resnet50_width: int = 64,
    ):
        super().__init__()
        import torchvision

        self.image_size = image_size
        self.input_px = input_px
        self.jaw_ratio = jaw_ratio
        if backbone == "alexnet":
            net = torchvision.models.alexnet(weights=None, num_classes=OUTPUTS)
            net.features[0] = _four_channel(net.features[0])
            if alexnet_hidden != 4096:  # a narrower head (the default scale's shrink; same layout)
                net.classifier = nn.Sequential(
                    nn.Dropout(0.5),
                    nn.Linear(256 * 6 * 6, alexnet_hidden),
                    nn.ReLU(inplace=True),
                    nn.Dropout(0.5),
                    nn.Linear(alexnet_hidden, alexnet_hidden),
                    nn.ReLU(inplace=True),
                    nn.Linear(alexnet_hidden, OUTPUTS),
                )
        elif backbone == "resnet50":
            net = torchvision.models.resnet50(
                weights=None, num_classes=OUTPUTS, width_per_group=resnet50_width
            )
            net.conv1 = _four_channel(net.conv1)
        else:
            raise ValueError(f"unknown regressor backbone {backbone!r}")
        self.net = net

    def forward(self, x):
        if x.shape[-1] != self.input_px:
            x = F.interpolate(
                x, size=(self.input_px, self.input_px), mode="bilinear", align_corners=False
            )
        return self.net(x.contiguous(memory_format=torch.channels_last))

    def targets(self, rectangles, rng):
        rects = np.asarray(rectangles)
        out = np.zeros((len(rects), OUTPUTS), np.float32)
        s = float(self.image_size)
        for i, r in enumerate(rects):
            valid = r[np.isfinite(r).all(axis=(1, 2))]
            g = rectangles_to_grasps(valid[rng.integers(len(valid))])
            out[i] = (g[0] / s, g[1] / s, np.cos(2 * g[2]), np.sin(2 * g[2]), g[3] / s, g[4] / s)
        return torch.from_numpy(out)

    def loss(self, outputs, targets):
        return F.smooth_l1_loss(outputs, targets, reduction="none").mean(dim=0).sum()

    def decode(self, outputs):
        o = outputs.detach().double().numpy()
        s = float(self.image_size)
        theta = 0.5 * np.arctan2(o[:, 3], o[:, 2])
        opening = np.abs(o[:, 4]) * s
        return np.stack(
            [
                o[:, 0] * s,
                o[:, 1] * s,
                (theta + np.pi / 2) % np.pi - np.pi / 2,
                opening,
                opening * self.jaw_ratio,
            ],
            axis=1,
        )
