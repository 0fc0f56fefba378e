"""Stage `calibration_generate` (studies/dvc.yaml): the calibration draw, the synthetic
Cornell-layout set with its held-out views and the Jacquard-layout set, rendered as the generate
stage renders them but with calibration.generate_seed (which validate keeps apart from
generate.seed). Its Jacquard set lets a budget's cost be timed on every kind of table cell
without running one on the tables' draw.

Reads: calibration.generate_seed, generate.* (the seed apart)
Writes: data/calibration/raw/synthetic-cornell/ (the held-out views in its heldout/),
data/calibration/raw/synthetic-jacquard/
"""

from fogl.cli import progress, run
from fogl.config import CALIBRATION_RAW, GenerateConfig, Params, calibration_seed
from fogl.data.synthetic.draw import write_draw

CORNELL_OUT = CALIBRATION_RAW / "synthetic-cornell"
JACQUARD_OUT = CALIBRATION_RAW / "synthetic-jacquard"


def read_params(p: Params) -> GenerateConfig:
    return GenerateConfig.from_params(p, calibration_seed(p))


def main() -> None:
    cfg = read_params(Params.load())
    n = write_draw(cfg, CORNELL_OUT, JACQUARD_OUT, progress)
    print(
        f"calibration_generate: generator seed {cfg.seed}: {n['cornell']} Cornell-layout "
        f"images, {n['heldout']} held-out views and {n['jacquard']} Jacquard-layout scenes"
    )


if __name__ == "__main__":
    run(main)
