"""Stage `prepare`: recategorise Cornell (Table I), crop around the grasps, resize, normalise depth,
and write compact tensors; the same for the held-out Cornell views and the Jacquard-layout set.
Once per budget, at its working size: the study budget's for the focus experiment and the
studies on the tables' draw, the sweep budget's for the five tables.

Reads: data.*, prepare.*, study_budget.size_px, sweep_budget.size_px
Writes: data/prepared/<study|sweep>/cornell/, .../cornell-heldout/ (from <data.cornell_dir>/heldout;
only a meta.json with "images": 0 where there is none), .../jacquard/ (the Table I count and the
contact sheet drawn from them are the data_report stage's).
"""

import numpy as np

from fogl.cli import progress, run
from fogl.config import BUDGETS, DataConfig, Params, PrepareConfig
from fogl.data.prepare import prepare_datasets
from fogl.data.prepared import PreparedRoot


def read_params(p: Params) -> tuple[DataConfig, dict[str, PrepareConfig]]:
    return DataConfig.from_params(p), {b: PrepareConfig.from_params(p, b) for b in BUDGETS}


def main() -> None:
    data, configs = read_params(Params.load())
    for budget, cfg in configs.items():
        root = PreparedRoot.of_budget(budget)
        cornell, heldout, jacquard = prepare_datasets(
            data, cfg, root.cornell, root.heldout, root.jacquard, progress
        )
        rects = np.array([len(r) for r in cornell["rectangles"]])
        n_heldout = 0 if heldout is None else len(heldout["rgb"])
        print(
            f"prepare: {budget} budget: {len(cornell['rgb'])} Cornell images "
            f"({rects.mean():.1f} positive rectangles each), {n_heldout} held-out views and "
            f"{len(jacquard['rgb'])} Jacquard scenes at {cfg.size_px} px"
        )
    for source, prepared in ((data.cornell_dir, cornell), (data.heldout_dir, heldout)):
        if prepared is not None and prepared["issues"]:
            print(f"prepare: worked around in {source}:\n{prepared['issues'].summary()}")


if __name__ == "__main__":
    run(main)
