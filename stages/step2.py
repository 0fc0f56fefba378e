"""Stage `step2`: FOGL Step 2: eliminated robots leave, each cluster federates on its own from the
Step-1 global model for the rest of the round budget.

Writes: results/focus/step2/ (cluster<k>.pt, record.json: clusters, weights, per-round history)
"""

from dataclasses import asdict, replace
from pathlib import Path

import torch

from fogl.federated.algorithms import make_strategy
from fogl.focus import Focus, load_step1
from fogl.io import atomic_dir, write_json
from fogl.method.fogl import run_step2, step2_clusters
from fogl.stage import progress, run

STEP1, OUT = Path("results/focus/step1"), Path("results/focus/step2")


def main() -> None:
    focus = Focus()
    env, s, spec = focus.env, focus.settings, focus.spec
    cfg = replace(s.fogl, light=spec.variant == "fogl-l")
    step1 = load_step1(STEP1)
    states, weights, history = run_step2(make_strategy(spec.method, s.prox_mu), cfg, env.model, env.robots, env.server, step1, s.rounds, env.test, s.evaluate_every, progress("step 2"))
    clusters, eliminated = step2_clusters(env.robots, step1.labels)
    with atomic_dir(OUT) as tmp:
        for k, state in enumerate(states):
            torch.save(state, tmp / f"cluster{k}.pt")
        write_json(tmp / "record.json", {"clusters": [[r.id for r in c] for c in clusters], "eliminated": eliminated, "weights": weights, "history": [asdict(h) for h in history]})
    print(f"step2: {len(clusters)} clusters for {len(history)} rounds")


if __name__ == "__main__":
    run(main)
