"""Stage `baseline`: the focus experiment's base algorithm X alone (the comparison for FOGL-X).

Reads: the top-level focus params (r, algorithm, variant, scenario, backbone, init) and the
simulation sections; data/shards   Writes: results/focus/baseline.json
"""

from dataclasses import asdict, replace
from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_run, focus_settings
from fogl.federated.loop import run_rounds
from fogl.io import write_json

OUT = Path("results/focus/baseline.json")


def read_params(p: Params):
    return focus_settings(p)


def main() -> None:
    spec, settings = read_params(Params.load())
    focus = focus_run(replace(spec, variant="none"), settings)
    res = run_rounds(
        focus.strategy, focus.env, focus.start, focus.schedule, progress=progress(spec.method)
    )
    final = res.history[-1].accuracy
    write_json(
        OUT,
        {"cell": focus.spec.label, "accuracy": final, "history": [asdict(h) for h in res.history]},
    )
    print(f"baseline: {focus.spec.label} {final:.2f}% after {focus.schedule.rounds} rounds")


if __name__ == "__main__":
    run(main)
