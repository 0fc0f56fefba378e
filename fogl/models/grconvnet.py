"""GR-ConvNet (Kumra, Joshi and Sahin, IROS 2020), as published, on 4-channel RGB-D input.

conv 9x9 -> two stride-2 4x4 convs -> 5 residual blocks -> three transposed convs -> four 2x2
heads (quality, cos 2theta, sin 2theta, width), BatchNorm after every conv, optional dropout before
the heads. For an ``S x S`` input (S divisible by 4) the heads return ``S x S`` maps.
Loss: the sum of four smooth-L1 terms. Decoding: see :func:`fogl.grasp.decode_grasp_maps`.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from ..grasp import decode_grasp_maps, encode_grasp_maps, rectangles_to_grasps
from .base import GraspModel


class ResidualBlock(nn.Module):
    def __init__(self, channels: int, groups: int = 1):
        super().__init__()
        self.conv1 = nn.Conv2d(channels * groups, channels * groups, 3, padding=1, groups=groups)
        self.bn1 = nn.BatchNorm2d(channels * groups)
        self.conv2 = nn.Conv2d(channels * groups, channels * groups, 3, padding=1, groups=groups)
        self.bn2 = nn.BatchNorm2d(channels * groups)

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        return x + self.bn2(self.conv2(y))


class GRConvNet(GraspModel):
    """GR-ConvNet. With ``groups = n`` the module holds n independent GR-ConvNets side by side
    (grouped convolutions, ``n x`` BatchNorm channels): input ``(B, 4n, S, S)``, output
    ``(B, 4n, S, S)``, model k on channels ``[4k, 4k + 4)``. The simulator trains all robots of a
    round in one such stack (:mod:`fogl.federated.cohort`); each parameter's first dimension is
    the models' concatenation, so stacking state dicts is concatenation along dim 0."""

    def __init__(
        self,
        image_size: int,
        channel_size: int = 32,
        dropout: float = 0.0,
        input_channels: int = 4,
        quality_sigma_px: float = 2.0,
        jaw_ratio: float = 0.5,
        groups: int = 1,
    ):
        super().__init__()
        if image_size % 4:
            raise ValueError(f"GR-ConvNet needs an image size divisible by 4, got {image_size}")
        c, g = channel_size, groups
        self.image_size = image_size
        self.channel_size = channel_size
        self.dropout_p = dropout
        self.groups = groups
        self.quality_sigma_px = quality_sigma_px
        self.jaw_ratio = jaw_ratio
        self.conv1 = nn.Conv2d(input_channels * g, c * g, 9, stride=1, padding=4, groups=g)
        self.bn1 = nn.BatchNorm2d(c * g)
        self.conv2 = nn.Conv2d(c * g, 2 * c * g, 4, stride=2, padding=1, groups=g)
        self.bn2 = nn.BatchNorm2d(2 * c * g)
        self.conv3 = nn.Conv2d(2 * c * g, 4 * c * g, 4, stride=2, padding=1, groups=g)
        self.bn3 = nn.BatchNorm2d(4 * c * g)
        self.res = nn.Sequential(*[ResidualBlock(4 * c, g) for _ in range(5)])
        self.conv4 = nn.ConvTranspose2d(
            4 * c * g, 2 * c * g, 4, stride=2, padding=1, output_padding=1, groups=g
        )
        self.bn4 = nn.BatchNorm2d(2 * c * g)
        self.conv5 = nn.ConvTranspose2d(
            2 * c * g, c * g, 4, stride=2, padding=2, output_padding=1, groups=g
        )
        self.bn5 = nn.BatchNorm2d(c * g)
        self.conv6 = nn.ConvTranspose2d(c * g, c * g, 9, stride=1, padding=4, groups=g)
        self.dropout = nn.Dropout(dropout) if dropout > 0 else nn.Identity()
        # the four 2x2 heads, as one conv with four output channels (same maths, one call)
        self.heads = nn.Conv2d(c * g, 4 * g, kernel_size=2, groups=g)

    def stacked(self, n: int) -> GRConvNet:
        """An empty stack of ``n`` models with this model's configuration (channels-last)."""
        return GRConvNet(
            self.image_size,
            self.channel_size,
            self.dropout_p,
            quality_sigma_px=self.quality_sigma_px,
            jaw_ratio=self.jaw_ratio,
            groups=n,
        ).to(memory_format=torch.channels_last)

    def forward(self, x, dropout=None):
        """``dropout``: a function applied in place of the model's own dropout (the stacked
        cohort passes one that draws each robot's mask from that robot's generator)."""
        x = x.contiguous(memory_format=torch.channels_last)
        x = F.relu(self.bn1(self.conv1(x)))
        x = F.relu(self.bn2(self.conv2(x)))
        x = F.relu(self.bn3(self.conv3(x)))
        x = self.res(x)
        x = F.relu(self.bn4(self.conv4(x)))
        x = F.relu(self.bn5(self.conv5(x)))
        x = self.conv6(x)
        return self.heads(self.dropout(x) if dropout is None or not self.training else dropout(x))

    @property
    def width_scale(self) -> float:
        # openings are encoded as a fraction of the image size
        return float(self.image_size)

    def targets(self, rectangles, rng=None):
        rects = np.asarray(rectangles)
        valid = np.isfinite(rects).all(axis=(2, 3))
        grasps = rectangles_to_grasps(np.nan_to_num(rects))
        return encode_grasp_maps(
            torch.from_numpy(grasps).float(),
            torch.from_numpy(valid),
            self.image_size,
            self.image_size,
            self.width_scale,
        )

    def loss(self, outputs, targets):
        # sum over the four maps of the mean smooth-L1 (GR-ConvNet)
        per_map = F.smooth_l1_loss(outputs, targets, reduction="none").mean(dim=(0, 2, 3))
        return per_map.sum()

    def decode(self, outputs):
        grasps, _ = decode_grasp_maps(
            outputs, 1, self.quality_sigma_px, self.width_scale, self.jaw_ratio
        )
        return grasps[:, 0]
