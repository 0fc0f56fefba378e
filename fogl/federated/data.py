"""In-memory grasp data: preprocessed network inputs and their rectangles (no decoding in the hot
loop)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..data.augment import network_input
from ..data.prepared import PreparedDataset
from ..data.views import N_VIEWS, view_images, view_rectangles


@dataclass
class GraspData:
    """``inputs``: ``(N, 4, S, S)`` float32 network inputs; ``rectangles``: ``(N, G, 4, 2)``
    NaN-padded
    positive rectangles in working pixels; ``rows``: rows of the prepared dataset they came from."""

    inputs: torch.Tensor
    rectangles: np.ndarray
    rows: np.ndarray

    @classmethod
    def from_prepared(
        cls, prepared: PreparedDataset, rows: Sequence[int] | None = None
    ) -> GraspData:
        rows = np.arange(len(prepared)) if rows is None else np.asarray(rows, dtype=np.int64)
        return cls(
            network_input(prepared.rgb[rows], prepared.depth[rows]), prepared.rectangles[rows], rows
        )

    def __len__(self) -> int:
        return len(self.inputs)

    def to(self, device: torch.device | str) -> GraspData:
        """The same data with its inputs on ``device`` (the rectangles stay NumPy arrays)."""
        return GraspData(self.inputs.to(device), self.rectangles, self.rows)

    def subset(self, idx: Sequence[int]) -> GraspData:
        idx = np.asarray(idx, dtype=np.int64)
        return GraspData(self.inputs[torch.from_numpy(idx)], self.rectangles[idx], self.rows[idx])

    def views(self, k: int) -> GraspData:
        """The first ``k`` exact views of every image (:mod:`fogl.data.views`), view-major: view
        ``v`` of image ``n`` is entry ``v * len(self) + n``."""
        if not 1 <= k <= N_VIEWS:
            raise ValueError(f"the number of views is 1..{N_VIEWS}, got {k}")
        if k == 1:
            return self
        size = self.inputs.shape[-1]
        return GraspData(
            torch.cat([view_images(self.inputs, v) for v in range(k)]),
            np.concatenate([view_rectangles(self.rectangles, v, size) for v in range(k)]),
            np.tile(self.rows, k),
        )

    @staticmethod
    def concat(parts: Sequence[GraspData]) -> GraspData:
        g = max(p.rectangles.shape[1] for p in parts)
        rects = [
            np.pad(
                p.rectangles,
                ((0, 0), (0, g - p.rectangles.shape[1]), (0, 0), (0, 0)),
                constant_values=np.nan,
            )
            for p in parts
        ]
        return GraspData(
            torch.cat([p.inputs for p in parts]),
            np.concatenate(rects),
            np.concatenate([p.rows for p in parts]),
        )
