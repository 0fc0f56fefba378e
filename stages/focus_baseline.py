"""Stage `baseline`: the focus experiment's base algorithm X alone (the comparison for FOGL-X),
once per seed.

Reads: seeds, the top-level focus params (r, algorithm, variant, scenario, backbone, init) and
the simulation sections; data/shards   Writes: results/focus/baseline/seed-<s>.json
"""

from dataclasses import asdict, replace
from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_runs, focus_settings
from fogl.federated.loop import run_rounds
from fogl.io import atomic_dir, seed_path, write_json

OUT = Path("results/focus/baseline")


def read_params(p: Params):
    return focus_settings(p)


def main() -> None:
    spec, settings = read_params(Params.load())
    finals = []
    with atomic_dir(OUT) as tmp:
        for focus in focus_runs(replace(spec, variant="none"), settings):
            desc = f"{spec.method} seed {focus.spec.seed}"
            res = run_rounds(
                focus.strategy, focus.env, focus.start, focus.schedule, progress=progress(desc)
            )
            finals.append(res.history[-1].accuracy)
            write_json(
                seed_path(tmp, focus.spec.seed, ".json"),
                {
                    "cell": focus.spec.run_label,
                    "accuracy": finals[-1],
                    "history": [asdict(h) for h in res.history],
                },
            )
    print(
        f"baseline: {replace(spec, variant='none').label} after {settings.rounds} rounds, seeds "
        f"{list(settings.seeds)}: " + ", ".join(f"{a:.2f}%" for a in finals)
    )


if __name__ == "__main__":
    run(main)
