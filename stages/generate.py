"""Stage `generate`: render the synthetic Cornell- and Jacquard-layout datasets, and the held-out
views of the Cornell set's objects.

Reads: generate.*   Writes: data/raw/synthetic-cornell/ (the held-out views in its heldout/),
data/raw/synthetic-jacquard/ (their contact sheet is the data_report stage's).
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import GenerateConfig, Params
from fogl.data.synthetic import directory_size_bytes
from fogl.data.synthetic.draw import write_draw

CORNELL_OUT = Path("data/raw/synthetic-cornell")
JACQUARD_OUT = Path("data/raw/synthetic-jacquard")


def read_params(p: Params) -> GenerateConfig:
    return GenerateConfig.from_params(p)


def main() -> None:
    cfg = read_params(Params.load())
    n = write_draw(cfg, CORNELL_OUT, JACQUARD_OUT, progress)
    mb = (directory_size_bytes(CORNELL_OUT) + directory_size_bytes(JACQUARD_OUT)) / 1e6
    print(
        f"generate: {n['cornell']} Cornell-layout images, {n['heldout']} held-out views of their "
        f"objects, {n['jacquard']} Jacquard-layout scenes at {cfg.jacquard_size_px} px, {mb:.1f} "
        "MB on disk"
    )


if __name__ == "__main__":
    run(main)
