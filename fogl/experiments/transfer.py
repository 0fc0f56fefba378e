"""The cross-category transfer matrix: one model per category (a lone robot at r = 1), scored on
every category's test images. It is how the synthetic benchmark's difficulty is calibrated: high
on the diagonal, imperfect off it, while one model on all categories does well."""

from __future__ import annotations

import numpy as np

from ..federated.data import GraspData
from ..federated.evaluation import correct_from_outputs, raw_outputs
from ..federated.robot import Robot
from ..federated.training import local_train
from ..models import GraspModel


def transfer_matrix(
    model: GraspModel,
    robots: list[Robot],
    start_state: dict,
    test: GraspData,
    test_categories: list[str],
    epochs: int,
    progress=None,
) -> tuple[np.ndarray, list[str]]:
    """``T[a, b]``: accuracy (%) on category b's test images of the model trained on robot a's
    shard alone for ``epochs`` epochs (rows and columns in robot order)."""
    names = [r.dominant for r in robots]
    columns = [np.array([c == name for c in test_categories]) for name in names]
    out = np.zeros((len(robots), len(robots)))
    for a, robot in enumerate(progress(robots) if progress else robots):
        state = local_train(
            model, start_state, robot.train_data, robot.cfg, robot.rng(0), epochs=epochs
        ).state
        ok = correct_from_outputs(model, raw_outputs(model, state, test.inputs), test)
        out[a] = [100.0 * ok[col].mean() if col.any() else np.nan for col in columns]
    return out, names
