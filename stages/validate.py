"""Stage `validate`: every param that any stage reads, checked before any stage runs.

DVC deletes a stage's outputs before it runs the stage's command, so a bad value found by the
stage itself (r = 1.5, algorithm = foo, sweep_budget.rounds = 0, partition.n_robots = 1000, a
data folder that does not exist)
would cost its previous outputs. Every other stage depends on this stage's output, so DVC runs
it first and stops on a bad value before anything is deleted. The output is one fixed line: it
does not change with the params, so a valid change reruns only the stages that read it.

Reads: every section   Writes: results/validated.txt
"""

import os
from pathlib import Path

from fogl.cli import run
from fogl.compute import Backend, check_store_for
from fogl.config import (
    BUDGETS,
    CalibrationConfig,
    DataConfig,
    GenerateConfig,
    Params,
    PrepareConfig,
    non_iid_ratio,
)
from fogl.errors import ConfigError
from fogl.experiments.focus import focus_settings
from fogl.experiments.settings import Settings
from fogl.io import atomic_file

OUT = Path("results/validated.txt")
# what the generate stage writes (dvc.yaml): these may be absent until it has run
GENERATED = ("data/raw/synthetic-cornell", "data/raw/synthetic-jacquard")


def read_params(p: Params) -> DataConfig:
    """What every stage's read_params reads (tests/test_pipeline_files.py checks the union)."""
    generate = GenerateConfig.from_params(p)
    CalibrationConfig.from_params(p).check_apart(generate, p.source)
    non_iid_ratio(p)
    focus_settings(p)  # the focus cell (r, algorithm, ...) and every section at the study budget
    for budget in BUDGETS:  # each budget with every simulation section (the partition too)
        PrepareConfig.from_params(p, budget)
        Settings.from_params(p, budget)
    backend = Backend.from_params(p)
    tracking = p.section("tracking")
    tracking.get("mlflow", bool)
    tracking.get("max_model_mb", float, low=0.0)
    check_store_for(backend, tracking.get("uri", str), p.source)
    return DataConfig.from_params(p)


def check_data_folders(data: DataConfig, source: str) -> None:
    for key in ("cornell_dir", "jacquard_dir"):
        folder = str(getattr(data, key))
        if Path(folder) not in map(Path, GENERATED) and not Path(folder).is_dir():
            raise ConfigError(f"{source}: data.{key} = {folder!r}: no such folder")


def main() -> None:
    p = Params.load()
    try:
        check_data_folders(read_params(p), p.source)
    except ConfigError as err:
        if os.environ.get("DVC_EXP_NAME") and Path(os.environ.get("DVC_ROOT", "")) == Path.cwd():
            # a workspace `dvc exp run -S` has written the value into params.yaml already
            raise ConfigError(
                f"{err}\n(`dvc exp run -S` has written this value into params.yaml: set it back "
                "there; `dvc exp run --temp` leaves the workspace untouched)"
            ) from None
        raise
    with atomic_file(OUT) as f:
        f.write("params.yaml checked: every stage's params are valid\n")
    print("validate: params.yaml is valid for every stage")


if __name__ == "__main__":
    run(main)
