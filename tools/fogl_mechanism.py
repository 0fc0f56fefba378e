"""FOGL's machinery at the default settings: eliminations, Step-1 length, clusters and their
agreement with the robots' categories, against the number of exact views each validation image
is scored under. Written to reports/fogl_mechanism.md (+ .json).

    python tools/fogl_mechanism.py                               # views 1 2 4 8, IID and r = 1
    python tools/fogl_mechanism.py --views 8 --r 0 0.25 0.5 0.75 1 --algorithms fedavg fednova
    python tools/fogl_mechanism.py --from-json                   # the report again, from the json

Every run is a FOGL cell of Table II (no data on the server) at the default params with
``fogl.views`` set. It reports what the mechanism did, never how accurate FOGL came out: the
number of views is chosen by how right the eliminations are, not by FOGL's accuracy against its
base algorithm: every Step-1 round, each local model is also scored on the test set (1246
images, about 1.4 points of error), and each elimination is judged by how much better its
replacement's model is there than the eliminated robot's (the *replacement gain*).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import fogl.method.fogl as fogl_method
from fogl.experiments import CellSpec, build_run
from fogl.experiments.pool import STUDY, run_study
from fogl.experiments.settings import Settings
from fogl.federated.evaluation import correct_from_outputs, many_outputs
from fogl.method import canonical_labels
from fogl.method.clustering import choose_bandwidth, mean_shift_labels
from fogl.method.fogl import cluster_agreement
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "fogl_mechanism"


class JudgedCrossEvaluation(fogl_method.CrossEvaluation):
    """Step 1's hook, also scoring every round's local models on the test set (diagnosis only:
    the method never sees these numbers)."""

    gains: list[float] = []

    def before_aggregate(self, round_idx, global_state, updates):
        out = super().before_aggregate(round_idx, global_state, updates)
        test = self.env_test
        acc = [
            100.0 * correct_from_outputs(self.model, y, test).mean()
            for y in many_outputs(self.model, [u.state for u in updates], test.inputs)
        ]
        index = {u.robot: n for n, u in enumerate(updates)}
        for j, i in self.rounds[-1].eliminated.items():
            if i >= 0:
                JudgedCrossEvaluation.gains.append(acc[index[i]] - acc[index[j]])
        return out


def _task(task: tuple) -> tuple[tuple, dict]:
    algorithm, r, views, seed = task
    settings = Settings.load(STUDY["params"], {"fogl.views": views})
    run = build_run(CellSpec(algorithm, r, variant="fogl", seed=seed), settings, STUDY["data"])
    JudgedCrossEvaluation.env_test, JudgedCrossEvaluation.gains = run.env.test, []
    fogl_method.CrossEvaluation = JudgedCrossEvaluation  # this worker's Step 1 uses the judge
    res = run.execute()
    f = res.fogl
    return task, {
        "step1_rounds": f["step1_rounds"],
        "by_rule": f["step1_by_rule"],
        "eliminated_per_round": [len(s["eliminated"]) for s in f["step1"]],
        "bandwidth": [s["bandwidth"] for s in f["step1"]],
        "eliminated": len(f["eliminated"]),
        "clusters": len(f["clusters"]),
        **cluster_agreement(f["clusters"], f["dominant_categories"]),
        "replacement_gain": list(JudgedCrossEvaluation.gains),
        "seconds": res.seconds,
    }


def floor_calibration(multipliers=(1.0, 1.5, 2.0, 2.5, 3.0), draws=10) -> list[str]:
    """The noise floor's multiplier on synthetic rows of M whose truth is known: robots alike
    (one binomial accuracy p on validation sets of 1-7 images) should form one cluster; two
    groups far above the noise (good on opposite halves of the sets) should form two. For every
    robot count 2-20 and ``draws`` seeded draws each."""
    lines = [
        "## The bandwidth's noise floor on synthetic rows",
        "",
        f"Rows of M drawn for 2-20 robots ({draws} draws each, validation sets of 1-7 images): "
        "*alike* robots share one accuracy p (uniform in 0.3-0.8), so any split is noise; *two "
        "groups* score 90 % on one half of the sets and 10 % on the other, so one cluster is a "
        "miss. Bandwidth: the neighbour estimate, at least the multiplier x the noise distance.",
        "",
        "| multiplier | alike robots split (%) | two groups found (%) |",
        "|---|---|---|",
    ]
    for mult in multipliers:
        split = found = total = 0
        for n in range(2, 21):
            for t in range(draws):
                rng = np.random.default_rng(1000 * n + t)
                sizes = rng.integers(1, 8, 20)
                x = 100.0 * rng.binomial(sizes, rng.uniform(0.3, 0.8), (n, 20)) / sizes
                bw = choose_bandwidth(x, sizes, None, 0.3, mult)
                split += len(set(mean_shift_labels(x, bw))) > 1
                p = np.where(np.arange(20) < 10, 0.9, 0.1)
                truth = [0 if k < (n + 1) // 2 else 1 for k in range(n)]
                rows = np.stack([p if g == 0 else 1 - p for g in truth])
                x = 100.0 * rng.binomial(sizes, rows) / sizes
                bw = choose_bandwidth(x, sizes, None, 0.3, mult)
                found += canonical_labels(mean_shift_labels(x, bw)) == tuple(truth)
                total += 1
        lines.append(f"| {mult:g} | {100 * split / total:.1f} | {100 * found / total:.1f} |")
    return lines


def summary_row(runs: list[dict]) -> list[str]:
    """One table row: the means over the runs (95% intervals where they vary by seed)."""
    lengths = [r["step1_rounds"] for r in runs]
    per_round = [np.mean(r["eliminated_per_round"]) for r in runs]
    gains = [g for r in runs for g in r["replacement_gain"]]
    return [
        mean_ci(gains).text(),
        f"{100 * np.mean(np.array(gains) < 0):.0f}" if gains else "-",
        mean_ci(per_round).text(),
        mean_ci([r["eliminated"] for r in runs]).text(),
        " ".join(f"{n}" for n in sorted(lengths)),
        f"{sum(r['by_rule'] for r in runs)}/{len(runs)}",
        mean_ci([r["clusters"] for r in runs]).text(),
        mean_ci([r["ari_category"] for r in runs]).text(),
        mean_ci([r["ari_home_office"] for r in runs]).text(),
        f"{np.mean([np.mean(r['bandwidth']) for r in runs]):.0f}",
    ]


def pooled_rows(results: dict, views: list[int]) -> list[str]:
    """Per number of views, every elimination of every cell and seed: how many, and the share
    whose replacement scores lower on the test set (± its 95% interval)."""
    lines = [
        "Pooled over the cells and seeds above, per number of views:",
        "",
        "| views | eliminations | replacements worse (%) |",
        "|---|---|---|",
    ]
    for k in views:
        gains = [g for (_, _, v, _), r in results.items() if v == k for g in r["replacement_gain"]]
        worse = mean_ci(100.0 * (g < 0) for g in gains)
        lines.append(f"| {k} | {len(gains)} | {worse.text()} |")
    return lines


def main() -> None:
    base = Settings.load(ROOT / "params.yaml")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--views", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--r", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--algorithms", nargs="+", default=["fedavg"])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(base.seeds))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--from-json", action="store_true", help="write the report from the saved runs")
    args = ap.parse_args()
    if args.from_json:
        saved = json.loads(OUT.with_suffix(".json").read_text())
        command, minutes = saved["command"], saved["minutes"]
        results = {}
        for key, run in saved["runs"].items():
            a, r, k, s = key.split("|")
            results[(a, float(r[2:]), int(k[6:]), int(s[5:]))] = run
        args.algorithms = sorted({a for a, _, _, _ in results})
        args.r, args.views = (
            sorted({r for _, r, _, _ in results}),
            sorted({k for *_, k, _ in results}),
        )
        args.seeds = sorted({s for *_, s in results})
    else:
        cells = [(a, r) for a in args.algorithms for r in args.r]
        tasks = [(a, r, k, s) for k in args.views for a, r in cells for s in args.seeds]
        results, minutes = run_study(_task, tasks, args.workers, "fogl mechanism", ROOT)
        command = (
            f"python tools/fogl_mechanism.py --views {' '.join(map(str, args.views))} --r "
            f"{' '.join(f'{r:g}' for r in args.r)} --algorithms {' '.join(args.algorithms)} "
            f"--seeds {' '.join(map(str, args.seeds))}"
        )
    f = base.fogl
    lines = [
        "# FOGL's mechanism against the number of validation views",
        "",
        f"Command: `{command}` ({minutes:.0f} min on {machine()}). FOGL cells of Table II (no "
        f"server data), default params otherwise: beta = {f.beta:g}, gamma = {f.gamma}, Step-1 "
        f"cap {f.step1_max_rounds} of {base.rounds} rounds, bandwidth estimated with a noise floor "
        f"of {f.bandwidth_noise_floor:g} x the measurement-noise distance. Means over seeds "
        f"{args.seeds} ± 95% interval. *Replacement gain*: test-set accuracy of the replacement's "
        "local model minus the eliminated robot's, over all eliminations of all rounds and seeds "
        "(their mean ± 95% interval); *replacements worse*: the share of eliminations whose "
        "replacement scores lower on the test set. *Eliminated per round*: robots eq. (2) "
        "eliminated in a Step-1 round, averaged over the rounds; *eliminated*: the robots Step 2 "
        "leaves out; "
        "*Step-1 lengths*: one per seed; *by rule*: runs whose Step 1 the stopping rule ended (the "
        "others the cap). ARI: adjusted Rand index of the Step-2 clusters against the robots' "
        "categories and their home/office group.",
        "",
        "| views | cell | replacement gain (points) | replacements worse (%) | eliminated per "
        "round | eliminated | Step-1 lengths | by rule | clusters | ARI category | ARI home/office "
        "| bandwidth (points) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k in args.views:
        for a in args.algorithms:
            for r in args.r:
                runs = [results[(a, r, k, s)] for s in args.seeds]
                column = "IID" if r == 0 else f"r={r:g}"
                lines.append(f"| {k} | fogl-{a} {column} | " + " | ".join(summary_row(runs)) + " |")
    lines += [""] + pooled_rows(results, args.views) + [""] + floor_calibration()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    raw = {f"{a}|r={r:g}|views={k}|seed={s}": v for (a, r, k, s), v in results.items()}
    OUT.with_suffix(".json").write_text(
        json.dumps({"command": command, "minutes": minutes, "runs": raw}, indent=1) + "\n"
    )
    print(f"fogl mechanism: {len(results)} runs in {minutes:.0f} min; report {OUT}.md")


if __name__ == "__main__":
    main()
