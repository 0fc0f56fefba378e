"""Stage `baseline`: the focus experiment's base algorithm X alone (the comparison for FOGL-X),
once per seed of the study budget, the seeds side by side (compute.workers processes).

Reads: study_budget, the top-level focus params (r, algorithm, variant, scenario, backbone, init),
the simulation sections and compute.workers; data/shards
Writes: results/focus/baseline/seed-<s>.json
"""

from dataclasses import asdict, replace
from pathlib import Path

from fogl.cli import progress, run
from fogl.config import Params
from fogl.experiments.focus import focus_settings, focus_workers, map_seeds
from fogl.federated.loop import run_rounds
from fogl.io import atomic_dir, seed_path, write_json

OUT = Path("results/focus/baseline")


def read_params(p: Params):
    return (*focus_settings(p), focus_workers(p))


def baseline(focus) -> dict:
    """One seed's base algorithm: its record (cell, final accuracy, curve)."""
    desc = f"{focus.spec.method} seed {focus.spec.seed}"
    res = run_rounds(
        focus.strategy, focus.env, focus.start, focus.schedule, progress=progress(desc)
    )
    return {
        "cell": focus.spec.run_label,
        "accuracy": res.history[-1].accuracy,
        "history": [asdict(h) for h in res.history],
    }


def main() -> None:
    spec, settings, workers = read_params(Params.load())
    base = replace(spec, variant="none")
    records = map_seeds(baseline, base, settings, workers)
    with atomic_dir(OUT) as tmp:
        for seed, record in zip(settings.seeds, records):
            write_json(seed_path(tmp, seed, ".json"), record)
    print(
        f"baseline: {base.label} after {settings.rounds} rounds, seeds "
        f"{list(settings.seeds)}: " + ", ".join(f"{r['accuracy']:.2f}%" for r in records)
    )


if __name__ == "__main__":
    run(main)
