"""Stage `step1`: FOGL Step 1 on the focus params: the base algorithm's rounds with
cross-evaluation, elimination (eq. (2)) and mean-shift clustering until the clustering is stable.

Writes: results/focus/step1/ (global_model.pt, record.json: per-round M, labels, eliminations)
"""

from dataclasses import replace
from pathlib import Path

from fogl.federated.algorithms import make_strategy
from fogl.focus import Focus, save_step1
from fogl.io import atomic_dir
from fogl.method.fogl import run_step1
from fogl.stage import progress, run

OUT = Path("results/focus/step1")


def main() -> None:
    focus = Focus()
    env, s, spec = focus.env, focus.settings, focus.spec
    cfg = replace(s.fogl, light=spec.variant == "fogl-l")
    step1 = run_step1(make_strategy(spec.method, s.prox_mu), cfg, env.model, env.robots, env.server, focus.start_state(), s.rounds, env.test, focus.aux_eval, s.evaluate_every, progress("step 1"))
    with atomic_dir(OUT) as tmp:
        save_step1(tmp, step1)
    last = step1.rounds[-1]
    print(f"step1: {len(step1.history)} rounds, {len({l for l in last.labels if l >= 0})} clusters, eliminated {sorted(last.eliminated)}, global model {step1.history[-1].accuracy:.2f}%")


if __name__ == "__main__":
    run(main)
