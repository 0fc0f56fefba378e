"""Stage `baseline`: the focus experiment's base algorithm X alone (the comparison for FOGL-X).

Reads: the top-level focus params (r, algorithm, scenario, backbone, init) and the simulation
sections; data/shards   Writes: results/focus/baseline.json
"""

from dataclasses import asdict, replace
from pathlib import Path

from fogl.federated.algorithms import make_strategy
from fogl.federated.loop import run_rounds
from fogl.focus import Focus
from fogl.io import write_json
from fogl.stage import progress, run

OUT = Path("results/focus/baseline.json")


def main() -> None:
    focus = Focus()
    spec = replace(focus.spec, variant="none")
    env, s = focus.env, focus.settings
    res = run_rounds(make_strategy(spec.method, s.prox_mu), env.model, env.robots, env.server, focus.start_state(), s.rounds, env.test, s.evaluate_every, progress=progress(spec.method))
    final = res.history[-1].accuracy
    write_json(OUT, {"cell": spec.label, "accuracy": final, "history": [asdict(h) for h in res.history]})
    print(f"baseline: {spec.label} {final:.2f}% after {s.rounds} rounds")


if __name__ == "__main__":
    run(main)
