"""Stage `prepare`: recategorise Cornell (Table I), crop around the grasps, resize, normalise depth,
and write compact tensors; the same for the held-out Cornell views and the Jacquard-layout set.

Reads: data.*, prepare.*   Writes: data/prepared/cornell/, data/prepared/cornell-heldout/ (from
<data.cornell_dir>/heldout; only a meta.json with "images": 0 where there is none),
data/prepared/jacquard/ (the Table I count and the contact sheet drawn from them are the
data_report stage's).
"""

from pathlib import Path

import numpy as np

from fogl.cli import progress, run
from fogl.config import DataConfig, Params, PrepareConfig
from fogl.data.prepare import prepare_datasets

CORNELL_OUT = Path("data/prepared/cornell")
HELDOUT_OUT = Path("data/prepared/cornell-heldout")
JACQUARD_OUT = Path("data/prepared/jacquard")


def read_params(p: Params) -> tuple[DataConfig, PrepareConfig]:
    return DataConfig.from_params(p), PrepareConfig.from_params(p)


def main() -> None:
    data, cfg = read_params(Params.load())
    cornell, heldout, jacquard = prepare_datasets(
        data, cfg, CORNELL_OUT, HELDOUT_OUT, JACQUARD_OUT, progress
    )
    rects = np.array([len(r) for r in cornell["rectangles"]])
    n_heldout = 0 if heldout is None else len(heldout["rgb"])
    print(
        f"prepare: {len(cornell['rgb'])} Cornell images ({rects.mean():.1f} positive rectangles "
        f"each), {n_heldout} held-out views and {len(jacquard['rgb'])} Jacquard scenes at "
        f"{cfg.size_px} px"
    )
    for source, prepared in ((data.cornell_dir, cornell), (data.heldout_dir, heldout)):
        if prepared is not None and prepared["issues"]:
            print(f"prepare: worked around in {source}:\n{prepared['issues'].summary()}")


if __name__ == "__main__":
    run(main)
