"""Stage `step1`: FOGL Step 1 on the focus params, once per seed of the study budget (the seeds side
by side, compute.workers processes): the base algorithm's rounds with cross-evaluation,
elimination (eq. (2)) and mean-shift clustering until the clustering is stable.

Reads: study_budget, the focus params, the simulation sections and compute.workers; data/shards
Writes: results/focus/step1/seed-<s>/ (global_model.pt, record.json: per-round M, labels,
eliminations)
"""

from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_settings, focus_workers, map_seeds, save_step1
from fogl.io import atomic_dir, seed_path
from fogl.method.fogl import Step1Outcome, run_step1

OUT = Path("results/focus/step1")


def read_params(p: Params):
    return (*focus_settings(p), focus_workers(p))


def step1(focus) -> tuple[Step1Outcome, str]:
    """One seed's Step 1 and its summary line."""
    out = run_step1(
        focus.strategy,
        focus.fogl_config,
        focus.env,
        focus.start,
        focus.schedule,
        progress(f"step 1 seed {focus.spec.seed}"),
    )
    clusters = len({label for label in out.labels if label >= 0})
    gone = [r.id for r, label in zip(focus.env.robots, out.labels) if label < 0]
    ended = "the rule" if out.by_rule else "the cap"
    line = (
        f"seed {focus.spec.seed}: {len(out.history)} rounds (ended by {ended}), {clusters} "
        f"clusters, eliminated {gone}, global model {out.history[-1].accuracy:.2f}%"
    )
    return out, line


def main() -> None:
    spec, settings, workers = read_params(Params.load())
    done = map_seeds(step1, spec, settings, workers)
    with atomic_dir(OUT) as tmp:
        for seed, (outcome, _) in zip(settings.seeds, done):
            save_step1(seed_path(tmp, seed), outcome)
    print("step1: " + "; ".join(line for _, line in done))


if __name__ == "__main__":
    run(main)
