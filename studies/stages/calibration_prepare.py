"""Stage `calibration_prepare` (studies/dvc.yaml): the calibration draw prepared as the prepare
stage prepares the tables' benchmark (Table I recategorisation, crops), once per budget at its
working resolution.

Reads: data.category_map, data.jacquard_depth, prepare.*, study_budget.size_px,
sweep_budget.size_px
Writes: data/calibration/prepared/<study|sweep>/cornell/, .../cornell-heldout/, .../jacquard/
"""

from fogl.cli import progress, run
from fogl.config import BUDGETS, DataConfig, Params, PrepareConfig, calibration_data
from fogl.data.prepare import prepare_datasets
from fogl.data.prepared import CALIBRATION_PREPARED, PreparedRoot


def read_params(p: Params) -> tuple[DataConfig, dict[str, PrepareConfig]]:
    return calibration_data(p), {b: PrepareConfig.from_params(p, b) for b in BUDGETS}


def main() -> None:
    data, configs = read_params(Params.load())
    for budget, cfg in configs.items():
        root = PreparedRoot.of_budget(budget, CALIBRATION_PREPARED)
        cornell, heldout, jacquard = prepare_datasets(
            data, cfg, root.cornell, root.heldout, root.jacquard, progress
        )
        n_heldout = 0 if heldout is None else len(heldout["rgb"])
        print(
            f"calibration_prepare: {budget} budget: {len(cornell['rgb'])} Cornell images, "
            f"{n_heldout} held-out views and {len(jacquard['rgb'])} Jacquard scenes at "
            f"{cfg.size_px} px in {root.path}"
        )


if __name__ == "__main__":
    run(main)
