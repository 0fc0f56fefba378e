"""Where a table cell's time goes, written to reports/profile.md (with the machine and command).

Runs representative cells of the default scale one after another in this process (one torch
thread, as a sweep worker does) under cProfile, and the first of them also under torch.profiler
for an operator-level view. Run from the repository root after `dvc repro` prepared the data:

    python benchmarks/profile_cells.py

The phases are cProfile cumulative times of named library functions; they nest only where the
table says so (cross-evaluation and auxiliary scoring are inside a round, not inside training).
"""

from __future__ import annotations

import cProfile
import pstats
import time
from pathlib import Path

import torch

from fogl.experiments import CellSpec, Datasets, run_cell
from fogl.experiments.settings import Settings
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]

OUT = ROOT / "reports" / "profile.md"
CELLS = (
    CellSpec("fedavg", 1.0),
    CellSpec("fedavg", 1.0, variant="fogl"),
    CellSpec("feddf", 1.0, variant="fogl-l", scenario="cornell"),
    CellSpec("fedavg", 1.0, scenario="cornell", backbone="resnet50"),
)
# (label, module file suffix, function name): cumulative time of each
PHASES = (
    (
        "local training (stacked cohort: augmentation, targets, forward, backward, Adam)",
        "federated/cohort.py",
        "train_cohort",
    ),
    ("  of which augmentation (image warps)", "data/augment.py", "warp_images"),
    ("  of which target maps (encoding rectangles)", "models/grconvnet.py", "targets"),
    ("local training, robot by robot (regressors)", "federated/robot.py", "train"),
    (
        "test-set evaluation (forward passes, decoding, metric)",
        "federated/evaluation.py",
        "accuracy",
    ),
    (
        "FOGL cross-evaluation (every model on every robot's validation set)",
        "method/fogl.py",
        "cross_evaluate",
    ),
    ("FOGL scoring on the server set", "method/fogl.py", "aux_profile"),
    ("server distillation (FedDF / FedDistill)", "federated/server.py", "distill"),
    ("aggregation", "federated/aggregation.py", "weighted_average"),
    ("grasp decoding and the rectangle metric", "grasp/metric.py", "correct_flags"),
    ("pretraining (Exp 4)", "experiments/run.py", "start_state"),
)


def cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    return sum(
        v[3]
        for (file, _, func), v in stats.stats.items()
        if func == name and file.replace("\\", "/").endswith(suffix)
    )


def main() -> None:
    settings = Settings.load(ROOT / "params.yaml", budget="sweep")
    torch.set_num_threads(settings.torch_threads)
    data = Datasets.load(
        ROOT / "data/prepared/sweep/cornell", ROOT / "data/prepared/sweep/jacquard"
    )
    rows, op_table = [], ""
    for i, spec in enumerate(CELLS):
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        if i == 0:
            with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as tp:
                prof.runcall(run_cell, spec, settings, data)
                wall = time.perf_counter() - t0
            op_table = tp.key_averages().table(sort_by="self_cpu_time_total", row_limit=12)
        else:
            prof.runcall(run_cell, spec, settings, data)
            wall = time.perf_counter() - t0
        stats = pstats.Stats(prof)
        rows.append(
            (
                spec.label,
                wall,
                {label: cumulative(stats, suffix, name) for label, suffix, name in PHASES},
            )
        )
        print(f"profile: {spec.label} {wall:.1f}s", flush=True)
    lines = [
        "# Profile of table cells",
        "",
        f"Machine: {machine()}. Command: `python benchmarks/profile_cells.py` (one process, "
        "one torch thread, default scale).",
        "Cumulative seconds per phase (cProfile; the first cell ran under torch.profiler as well, "
        "which slows it).",
        "",
        "| phase | " + " | ".join(f"`{label.replace('|', ' ')}`" for label, _, _ in rows) + " |",
        "|---|" + "---|" * len(rows),
        "| **wall time** | " + " | ".join(f"**{wall:.1f}**" for _, wall, _ in rows) + " |",
    ]
    for label, _, _ in PHASES:
        lines.append(
            f"| {label} | " + " | ".join(f"{phases[label]:.1f}" for _, _, phases in rows) + " |"
        )
    lines += [
        "",
        f"## Operators of `{rows[0][0]}` (torch.profiler, self CPU time)",
        "",
        "```",
        op_table,
        "```",
        "",
    ]
    OUT.write_text("\n".join(lines) + "\n")
    print(f"profile: {len(rows)} cells; report {OUT}")


if __name__ == "__main__":
    main()
