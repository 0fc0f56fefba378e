"""The roofline benchmark's FLOP counter: exact for grouped convolutions, forward and backward
(known answers derived by hand)."""

import importlib.util
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("roofline", ROOT / "benchmarks" / "roofline.py")
roofline = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(roofline)


def test_grouped_convolution_flop_forward_and_backward():
    conv = torch.nn.Conv2d(8, 16, 3, padding=1, groups=4)
    x = torch.randn(2, 8, 10, 10)
    # one output value: (8 / 4 input channels) x 3 x 3 multiply-adds = 18 MACs = 36 FLOP;
    # 2 images x 16 channels x 10 x 10 positions of them
    forward = 36 * 2 * 16 * 10 * 10
    assert roofline.counted(lambda: conv(x)) == forward
    # backward: the weight gradient only (the data needs none), then weight and input
    assert roofline.counted(lambda: conv(x).sum().backward()) == 2 * forward
    x.requires_grad_(True)
    assert roofline.counted(lambda: conv(x).sum().backward()) == 3 * forward


def test_transposed_convolution_flop():
    deconv = torch.nn.ConvTranspose2d(4, 2, 4, stride=2, padding=1, groups=2)
    x = torch.randn(1, 4, 5, 5)
    # every input value of a group meets (2 / 2 output channels) x 4 x 4 weights: 16 MACs
    forward = 2 * 16 * 4 * 5 * 5
    assert roofline.counted(lambda: deconv(x)) == forward
    assert roofline.counted(lambda: deconv(x).sum().backward()) == 2 * forward
