"""FOGL's mechanism on the tables' benchmark: what Step 1 and Step 2 did in Table II's FOGL-FedAvg
cells, never how accurate FOGL came out. It reports a result, so it runs on the benchmark the
tables run on, at the study budget (``data/prepared/study/``).

At the default ``fogl.views``, per column of Table II (r = 0 ... 1.0): the Step-2 clusters (how
many, and their adjusted Rand index against the robots' categories and against their home/office
group), the robots eliminated (per Step-1 round, and those Step 2 leaves out), Step 1's length and
what ended it. Against the number of exact views each validation image is scored under
(:data:`VIEWS`), the same at IID and r = 1.0. Every cell runs judged
(:meth:`fogl.experiments.settings.Settings.judged`): each elimination's two local models are
scored on the test set (diagnosis only: the method never sees these numbers), and the
elimination is judged by how much better its replacement's model is there than the eliminated
robot's (the *replacement gain*). The cells are kept in the cell cache: those at the default
views are the premise study's FOGL-FedAvg cells, run once. Last, the bandwidth's noise floor on
synthetic rows of M whose truth is known.

A task is ``(algorithm, r, views, seed)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..experiments.paper import RATIOS as TABLE_II_COLUMNS
from ..experiments.settings import Settings
from ..experiments.spec import CellResult, CellSpec
from ..method import canonical_labels
from ..method.clustering import choose_bandwidth, mean_shift_labels
from ..method.fogl import cluster_agreement
from ..reporting.intervals import Interval, mean_ci
from .common import StudyContext, write_files

COMMAND = "dvc repro studies/dvc.yaml:fogl_mechanism"
ALGORITHMS = ("fedavg",)
RATIOS = tuple(r for r, _ in TABLE_II_COLUMNS)  # Table II's columns, at the default views
VIEWS = (1, 2, 4, 8)  # the views compared, at IID and r = 1.0 (the default's always among them)
VIEWS_RATIOS = (0.0, 1.0)
VIEWS_SEEDS = 3  # the views are compared over the first three seeds (the study fits an hour)


def column_name(r: float) -> str:
    return dict(TABLE_II_COLUMNS)[float(r)]


def view_seeds(seeds: Sequence[int]) -> list[int]:
    """The seeds every number of views is compared over: the first :data:`VIEWS_SEEDS`."""
    return list(seeds)[:VIEWS_SEEDS]


def study_tasks(seeds: Sequence[int], default_views: int) -> list[tuple]:
    """Every run: each column at the default views over every seed, and IID and r = 1.0 at every
    other number of views over :func:`view_seeds`."""
    tasks = [(a, r, default_views, s) for a in ALGORITHMS for r in RATIOS for s in seeds]
    for k in sorted(set(VIEWS) - {default_views}):
        tasks += [(a, r, k, s) for a in ALGORITHMS for r in VIEWS_RATIOS for s in view_seeds(seeds)]
    return tasks


def mechanism(res: CellResult) -> dict:
    """What a judged FOGL cell's record says of its mechanism (its accuracy left out)."""
    f = res.fogl
    gains = [g for s in f["step1"] for g in s.get("replacement_gain", [])]
    return {
        "step1_rounds": f["step1_rounds"],
        "by_rule": f["step1_by_rule"],
        "eliminated_per_round": [len(s["eliminated"]) for s in f["step1"]],
        "bandwidth": [s["bandwidth"] for s in f["step1"]],
        "eliminated": len(f["eliminated"]),
        "eliminated_robots": list(f["eliminated"]),
        "clusters": len(f["clusters"]),
        "cluster_sizes": [len(c) for c in f["clusters"]],
        **cluster_agreement(f["clusters"], f["dominant_categories"]),
        "replacement_gain": gains,
        "seconds": res.seconds,
    }


def run_task(context: StudyContext, task: tuple) -> dict:
    """One judged FOGL cell with ``fogl.views`` set (its settings otherwise the context's), from
    the cell cache where it ran before."""
    algorithm, r, views, seed = task
    if not context.settings().fogl.judge_eliminations:
        raise ValueError("the mechanism reads judged cells: build the context with judged=True")
    spec = CellSpec(algorithm, r, variant="fogl", seed=seed)
    return mechanism(context.cell(spec, {"fogl.views": views}))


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
    """One row of the views table: the means over the runs (95% intervals where they vary by
    seed)."""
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


def column_summary(runs: list[dict]) -> dict:
    """One column at the default views: per seed and as mean ± 95% half-width."""

    def iv(values) -> dict:
        i = mean_ci(values)
        return {"mean": i.mean, "half_width": i.half_width, "n": i.n}

    return {
        "clusters": iv(r["clusters"] for r in runs),
        "ari_category": iv(r["ari_category"] for r in runs),
        "ari_home_office": iv(r["ari_home_office"] for r in runs),
        "eliminated": iv(r["eliminated"] for r in runs),
        "eliminated_per_round": iv(np.mean(r["eliminated_per_round"]) for r in runs),
        "per_seed": {
            k: [r[k] for r in runs]
            for k in ("clusters", "ari_category", "ari_home_office", "eliminated", "step1_rounds")
        },
    }


def pooled_rows(results: dict, views: list[int], seeds: Sequence[int]) -> list[str]:
    """Per number of views, every elimination of every cell at IID and r = 1.0 over ``seeds``:
    how many, and the share whose replacement scores lower on the test set (± its 95%
    interval)."""
    lines = [
        "Pooled over the cells and seeds above, per number of views:",
        "",
        "| views | eliminations | replacements worse (%) |",
        "|---|---|---|",
    ]
    for k in views:
        gains = [
            g
            for (_, r, v, s), res in results.items()
            if v == k and r in VIEWS_RATIOS and s in seeds
            for g in res["replacement_gain"]
        ]
        worse = mean_ci(100.0 * (g < 0) for g in gains)
        lines.append(f"| {k} | {len(gains)} | {worse.text()} |")
    return lines


def _text(d: dict) -> str:
    return Interval(d["mean"], d["half_width"], d["n"]).text()


def report(
    results: dict,
    seeds: Sequence[int],
    settings: Settings,
    minutes: float,
    machine: str,
    markdown: Path,
    json_path: Path,
) -> str:
    """reports/fogl_mechanism.md and its JSON; returns the Markdown."""
    f = settings.fogl
    default_views = f.views
    views = sorted({k for (_, _, k, _) in results})
    lines = [
        "# FOGL's mechanism on the tables' benchmark",
        "",
        f"Command: `{COMMAND}` ({len(results)} runs; {minutes:.0f} min on {machine}).",
        "",
        "On the tables' benchmark at the study budget (`data/prepared/study/`, the prepare "
        f"stage's output; {settings.budget_now.text()}): Table II's FOGL-FedAvg cells (no server "
        "data), default params otherwise: "
        f"beta = {f.beta:g}, gamma = {f.gamma}, Step-1 cap {f.step1_max_rounds} of "
        f"{settings.rounds} rounds, bandwidth estimated with a noise floor of "
        f"{f.bandwidth_noise_floor:g} x the measurement-noise distance, {default_views} views. "
        f"Means over seeds {list(seeds)} ± 95% interval. What the mechanism did, never how "
        "accurate FOGL came out (that is Table II's). ARI: adjusted Rand index of the Step-2 "
        "clusters (the robots not eliminated) against the robots' categories and against their "
        "home/office group (1 = the same grouping, about 0 = chance; each robot has a category "
        "of its own, so the category ARI is 0 whenever two robots share a cluster); "
        "*eliminated*: the robots Step 2 leaves out (of "
        f"{settings.partition.n_robots}); *eliminated per round*: robots eq. (2) eliminated in "
        "a Step-1 round, averaged over the rounds.",
        "",
        f"## Per column, at the default {default_views} views",
        "",
        "| column | clusters | ARI category | ARI home/office | eliminated | eliminated per "
        "round | clusters per seed | eliminated per seed | Step-1 lengths |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    columns = {}
    for a in ALGORITHMS:
        for r in RATIOS:
            runs = [results[(a, r, default_views, s)] for s in seeds]
            c = column_summary(runs)
            columns[f"{a}|{column_name(r)}"] = c
            ps = c["per_seed"]
            lines.append(
                f"| fogl-{a} {column_name(r)} | {_text(c['clusters'])} | "
                f"{_text(c['ari_category'])} | {_text(c['ari_home_office'])} | "
                f"{_text(c['eliminated'])} | {_text(c['eliminated_per_round'])} | "
                f"{' '.join(map(str, ps['clusters']))} | "
                f"{' '.join(map(str, ps['eliminated']))} | "
                f"{' '.join(map(str, ps['step1_rounds']))} |"
            )
    lines += [
        "",
        "## Against the number of views, at IID and r = 1.0",
        "",
        f"Over seeds {view_seeds(seeds)}, the first {VIEWS_SEEDS} (every number of views on the "
        "same seeds). *Replacement gain*: test-set accuracy of the replacement's local model "
        "minus the eliminated robot's, over all eliminations of all rounds and seeds (their "
        "mean ± 95% "
        "interval); *replacements worse*: the share of eliminations whose replacement scores "
        "lower on the test set. *Step-1 lengths*: one per seed; *by rule*: runs whose Step 1 "
        "the stopping rule ended (the others the cap).",
        "",
        "| views | cell | replacement gain (points) | replacements worse (%) | eliminated per "
        "round | eliminated | Step-1 lengths | by rule | clusters | ARI category | ARI home/office "
        "| bandwidth (points) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k in views:
        for a in ALGORITHMS:
            for r in VIEWS_RATIOS:
                runs = [results[(a, r, k, s)] for s in view_seeds(seeds)]
                mark = " (default)" if k == default_views else ""
                lines.append(
                    f"| {k}{mark} | fogl-{a} {column_name(r)} | "
                    + " | ".join(summary_row(runs))
                    + " |"
                )
    lines += [""] + pooled_rows(results, views, view_seeds(seeds)) + [""] + floor_calibration()
    text = "\n".join(lines) + "\n"
    raw = {
        f"{a}|{column_name(r)}|views={k}|seed={s}": v for (a, r, k, s), v in sorted(results.items())
    }
    record = {
        "command": COMMAND,
        "seeds": list(seeds),
        "default_views": default_views,
        "minutes": minutes,
        "columns": columns,
        "runs": raw,
    }
    write_files(markdown, json_path, text, record)
    return text
