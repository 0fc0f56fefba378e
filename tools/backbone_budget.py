"""Exp 5's regression backbones (AlexNet, ResNet-50): does their Oracle learn, and at what budget?
Written to reports/backbone_budget.md (+ .json).

    python tools/backbone_budget.py                        # budgets 2x1 6x1 6x3, seeds 0 1 2
    python tools/backbone_budget.py --budgets 6x3 12x3 --backbones resnet50

Each run is Table VI's Oracle cell (central training on all robots' training images for
rounds x local epochs epochs, the Cornell 'others' set on the server) with ``regressors.rounds``
and ``regressors.local_epochs`` set, the rest at the default params. A cell also scores its
untrained start model, so a run that did not learn shows as one. The budget is chosen from the
Oracle alone, never from how a federated method compares with another.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fogl.experiments import CellSpec, build_run
from fogl.experiments.pool import STUDY, run_study
from fogl.experiments.settings import Settings
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "backbone_budget"


def _task(task: tuple) -> tuple[tuple, dict]:
    backbone, (rounds, epochs), seed = task
    overrides = {
        "regressors.rounds": rounds,
        "regressors.local_epochs": epochs,
        "regressors.step1_max_rounds": rounds - 1,
    }
    settings = Settings.load(STUDY["params"], overrides)
    spec = CellSpec("oracle", 1.0, scenario="cornell", backbone=backbone, seed=seed)
    res = build_run(spec, settings, STUDY["data"]).execute()
    return task, {
        "accuracy": res.accuracy,
        "start": res.start_accuracy,
        "n_test": res.n_test,
        "seconds": res.seconds,
    }


def budget(text: str) -> tuple[int, int]:
    rounds, epochs = text.split("x")
    return int(rounds), int(epochs)


def main() -> None:
    base = Settings.load(ROOT / "params.yaml")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budgets", type=budget, nargs="+", default=[(2, 1), (6, 1), (6, 3)])
    ap.add_argument("--backbones", nargs="+", default=["alexnet", "resnet50"])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(base.seeds))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    tasks = [(b, k, s) for k in args.budgets for b in args.backbones for s in args.seeds]
    tasks.sort(key=lambda t: -t[1][0] * t[1][1])  # the longest first: the pool ends together
    results, minutes = run_study(_task, tasks, args.workers, "backbone budget", ROOT)
    names = " ".join(f"{r}x{e}" for r, e in args.budgets)
    command = (
        f"python tools/backbone_budget.py --budgets {names} --backbones "
        f"{' '.join(args.backbones)} --seeds {' '.join(map(str, args.seeds))}"
    )
    lines = [
        "# Exp 5's regression backbones: Oracle accuracy against the budget",
        "",
        f"Command: `{command}` ({minutes:.0f} min on {machine()}). Table VI's Oracle cell "
        f"(central training for rounds x epochs epochs at batch {base.regressor_train.batch_size}, "
        f"learning rate {base.train.lr:g} x {base.train.lr_decay:g} per round). Test accuracy (%) "
        f"on {next(iter(results.values()))['n_test']} images, mean over seeds "
        f"{args.seeds} ± 95% interval; *start*: the untrained start model; minutes: one run's "
        "wall time (two runs side by side).",
        "",
        "| backbone | rounds x epochs | Oracle (%) | start (%) | minutes |",
        "|---|---|---|---|---|",
    ]
    for b in args.backbones:
        for k in args.budgets:
            runs = [results[(b, k, s)] for s in args.seeds]
            lines.append(
                f"| {b} | {k[0]} x {k[1]} | {mean_ci(r['accuracy'] for r in runs).text()} "
                f"| {mean_ci(r['start'] for r in runs).text()} "
                f"| {sum(r['seconds'] for r in runs) / len(runs) / 60:.1f} |"
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    raw = {f"{b}|{k[0]}x{k[1]}|seed={s}": v for (b, k, s), v in results.items()}
    OUT.with_suffix(".json").write_text(
        json.dumps({"command": command, "runs": raw}, indent=1) + "\n"
    )
    print(f"backbone budget: {len(tasks)} runs in {minutes:.0f} min; report {OUT}.md")


if __name__ == "__main__":
    main()
