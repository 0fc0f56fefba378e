"""Stage `step1`: FOGL Step 1 on the focus params, once per seed: the base algorithm's rounds
with cross-evaluation, elimination (eq. (2)) and mean-shift clustering until the clustering is
stable.

Reads: seeds, the focus params and the simulation sections; data/shards
Writes: results/focus/step1/seed-<s>/ (global_model.pt, record.json: per-round M, labels,
eliminations)
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_runs, focus_settings, save_step1
from fogl.io import atomic_dir, seed_path
from fogl.method.fogl import run_step1

OUT = Path("results/focus/step1")


def read_params(p: Params):
    return focus_settings(p)


def main() -> None:
    lines = []
    with atomic_dir(OUT) as tmp:
        for focus in focus_runs(*read_params(Params.load())):
            step1 = run_step1(
                focus.strategy,
                focus.fogl_config,
                focus.env,
                focus.start,
                focus.schedule,
                progress(f"step 1 seed {focus.spec.seed}"),
            )
            save_step1(seed_path(tmp, focus.spec.seed), step1)
            clusters = len({label for label in step1.labels if label >= 0})
            out = [r for r, label in zip(focus.env.robots, step1.labels) if label < 0]
            ended = "the rule" if step1.by_rule else "the cap"
            lines.append(
                f"seed {focus.spec.seed}: {len(step1.history)} rounds (ended by {ended}), "
                f"{clusters} clusters, eliminated {[r.id for r in out]}, global model "
                f"{step1.history[-1].accuracy:.2f}%"
            )
    print("step1: " + "; ".join(lines))


if __name__ == "__main__":
    run(main)
