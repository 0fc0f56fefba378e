"""Stage `step1`: FOGL Step 1 on the focus params: the base algorithm's rounds with
cross-evaluation, elimination (eq. (2)) and mean-shift clustering until the clustering is stable.

Reads: the focus params and the simulation sections; data/shards
Writes: results/focus/step1/ (global_model.pt, record.json: per-round M, labels, eliminations)
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_run, focus_settings, save_step1
from fogl.io import atomic_dir
from fogl.method.fogl import run_step1

OUT = Path("results/focus/step1")


def read_params(p: Params):
    return focus_settings(p)


def main() -> None:
    focus = focus_run(*read_params(Params.load()))
    step1 = run_step1(
        focus.strategy,
        focus.fogl_config,
        focus.env,
        focus.start,
        focus.schedule,
        progress("step 1"),
    )
    with atomic_dir(OUT) as tmp:
        save_step1(tmp, step1)
    last = step1.rounds[-1]
    clusters = len({label for label in last.labels if label >= 0})
    print(
        f"step1: {len(step1.history)} rounds, {clusters} clusters, eliminated "
        f"{sorted(last.eliminated)}, "
        f"global model {step1.history[-1].accuracy:.2f}%"
    )


if __name__ == "__main__":
    run(main)
