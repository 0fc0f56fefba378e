"""Stage `step2`: FOGL Step 2, once per seed: eliminated robots leave, each cluster federates on
its own from the Step-1 global model for the rest of the round budget.

Reads: seeds, the focus params and the simulation sections; data/shards, results/focus/step1
Writes: results/focus/step2/seed-<s>/ (cluster<k>.pt, record.json: clusters, weights, per-round
history)
"""

from dataclasses import asdict
from pathlib import Path

import torch

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_runs, focus_settings, load_step1
from fogl.io import atomic_dir, seed_path, write_json
from fogl.method.fogl import run_step2, step2_clusters

STEP1, OUT = Path("results/focus/step1"), Path("results/focus/step2")


def read_params(p: Params):
    return focus_settings(p)


def main() -> None:
    lines = []
    with atomic_dir(OUT) as tmp:
        for focus in focus_runs(*read_params(Params.load())):
            seed = focus.spec.seed
            step1 = load_step1(seed_path(STEP1, seed))
            states, weights, history = run_step2(
                focus.strategy,
                focus.fogl_config,
                focus.env,
                step1,
                focus.schedule,
                progress(f"step 2 seed {seed}"),
            )
            clusters, eliminated = step2_clusters(focus.env.robots, step1.labels)
            out = seed_path(tmp, seed)
            out.mkdir()
            for k, state in enumerate(states):
                torch.save(state, out / f"cluster{k}.pt")
            record = {
                "clusters": [[r.id for r in c] for c in clusters],
                "eliminated": eliminated,
                "weights": weights,
                "history": [asdict(h) for h in history],
            }
            write_json(out / "record.json", record)
            lines.append(f"seed {seed}: {len(clusters)} clusters for {len(history)} rounds")
    print("step2: " + "; ".join(lines))


if __name__ == "__main__":
    run(main)
