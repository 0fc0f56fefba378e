"""Stage `step2`: FOGL Step 2, once per seed of the study budget (the seeds side by side,
compute.workers processes): eliminated robots leave, each cluster federates on its own from the
Step-1 global model for the rest of the round budget.

Reads: study_budget, the focus params, the simulation sections and compute.workers; data/shards,
results/focus/step1
Writes: results/focus/step2/seed-<s>/ (cluster<k>.pt, record.json: clusters, weights, per-round
history)
"""

from dataclasses import asdict
from pathlib import Path

import torch

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_settings, focus_workers, load_step1, map_seeds
from fogl.io import atomic_dir, seed_path, write_json
from fogl.method.fogl import run_step2, step2_clusters

STEP1, OUT = Path("results/focus/step1"), Path("results/focus/step2")


def read_params(p: Params):
    return (*focus_settings(p), focus_workers(p))


def step2(focus) -> tuple[list, dict]:
    """One seed's Step 2: the cluster models and the record."""
    seed = focus.spec.seed
    outcome = load_step1(seed_path(STEP1, seed))
    states, weights, history = run_step2(
        focus.strategy,
        focus.fogl_config,
        focus.env,
        outcome,
        focus.schedule,
        progress(f"step 2 seed {seed}"),
    )
    clusters, eliminated = step2_clusters(focus.env.robots, outcome.labels)
    record = {
        "clusters": [[r.id for r in c] for c in clusters],
        "eliminated": eliminated,
        "weights": weights,
        "history": [asdict(h) for h in history],
    }
    return states, record


def main() -> None:
    spec, settings, workers = read_params(Params.load())
    done = map_seeds(step2, spec, settings, workers)
    lines = []
    with atomic_dir(OUT) as tmp:
        for seed, (states, record) in zip(settings.seeds, done):
            out = seed_path(tmp, seed)
            out.mkdir()
            for k, state in enumerate(states):
                torch.save(state, out / f"cluster{k}.pt")
            write_json(out / "record.json", record)
            lines.append(
                f"seed {seed}: {len(record['clusters'])} clusters for "
                f"{len(record['history'])} rounds"
            )
    print("step2: " + "; ".join(lines))


if __name__ == "__main__":
    run(main)
