"""Stage `ensemble`: evaluate the FOGL output ensemble of the cluster models on the test set of
each seed, compare with the base algorithm (the gain paired by seed: mean and 95% interval),
write the focus metrics and plots, log both runs of every seed to MLflow.

Reads: seeds, the focus params, the simulation sections, tracking.mlflow and tracking.uri;
data/shards and the baseline, step1 and step2 outputs
Writes: reports/metrics.json, reports/focus/curves.csv, reports/figures/focus_cross_evaluation.png
"""

import csv
import math
from dataclasses import asdict, replace
from pathlib import Path

import torch

from fogl.cli import run
from fogl.config import Params
from fogl.experiments.focus import focus_runs, focus_settings, load_step1
from fogl.experiments.run import fogl_record
from fogl.experiments.spec import CellResult
from fogl.federated.evaluation import ensemble_accuracy
from fogl.io import atomic_file, read_json, seed_path, write_json
from fogl.method.fogl import FoglResult, cluster_agreement
from fogl.models import build_model
from fogl.models.ensemble import ensemble_from_states
from fogl.reporting.figures import cross_evaluation_heatmap, profile_heatmap
from fogl.reporting.intervals import mean_ci

STEP1, STEP2 = Path("results/focus/step1"), Path("results/focus/step2")
BASELINE = Path("results/focus/baseline")
METRICS, CURVES = Path("reports/metrics.json"), Path("reports/focus/curves.csv")
HEATMAP = Path("reports/figures/focus_cross_evaluation.png")


def read_params(p: Params):
    tracking = p.section("tracking")
    return (*focus_settings(p), tracking.get("mlflow", bool), tracking.get("uri", str))


def evaluate_seed(focus, mlflow: bool) -> tuple[dict, list[list], dict]:
    """One seed's FOGL ensemble against its baseline: (metrics, curve rows (round, base, FOGL
    accuracy), what the heatmap draws)."""
    spec, env, seed = focus.spec, focus.env, focus.spec.seed
    step1 = load_step1(seed_path(STEP1, seed))
    step2 = read_json(seed_path(STEP2, seed) / "record.json")
    files = [seed_path(STEP2, seed) / f"cluster{k}.pt" for k in range(len(step2["clusters"]))]
    states = [torch.load(f, weights_only=True) for f in files]
    history = [asdict(h) for h in step1.history] + step2["history"]
    res = FoglResult(
        history,
        len(step1.history),
        step1.by_rule,
        step1.rounds,
        step2["clusters"],
        step2["eliminated"],
        states,
        step2["weights"],
        step1.state,
    )
    record = fogl_record(env, res)
    fogl_acc = ensemble_accuracy(env.model, states, env.test, step2["weights"])
    result = CellResult.from_history(spec, fogl_acc, history, fogl=record)
    base = read_json(seed_path(BASELINE, seed, ".json"))
    names = record["dominant_categories"]
    metrics = {
        "seed": seed,
        "fogl_accuracy": round(fogl_acc, 2),
        "base_accuracy": round(base["accuracy"], 2),
        "gain": round(fogl_acc - base["accuracy"], 2),
        "step1_rounds": record["step1_rounds"],
        "n_clusters": len(record["clusters"]),
        "n_eliminated": len(record["eliminated"]),
        "clusters": record["clusters"],
        "eliminated": record["eliminated"],
        "cluster_accuracy": [round(a, 2) for a in record["cluster_accuracy"]],
        "bytes_down": result.bytes_down,
        "bytes_up": result.bytes_up,
        **{k: round(v, 3) for k, v in cluster_agreement(record["clusters"], names).items()},
    }
    base_by_round = {h["round"]: h["accuracy"] for h in base["history"]}
    curve = [[h["round"] + 1, base_by_round.get(h["round"]), h["accuracy"]] for h in history]
    if mlflow:
        from fogl.tracking import log_cell

        model = ensemble_from_states(
            lambda: build_model(focus.settings.model), states, step2["weights"]
        )
        log_cell(
            result,
            focus.settings,
            stage="ensemble",
            model_files=files,
            ensemble_model=model,
            extra_tags={"focus": "fogl"},
        )
        base_result = CellResult.from_history(
            replace(spec, variant="none"), base["accuracy"], base["history"]
        )
        log_cell(base_result, focus.settings, stage="baseline", extra_tags={"focus": "baseline"})
    return metrics, curve, {"step1": step1, "names": names}


def main() -> None:
    spec, settings, mlflow, uri = read_params(Params.load())
    if mlflow:
        from fogl.tracking import use_store

        use_store(uri)
    per_seed, curves, first = [], [], None
    for focus in focus_runs(spec, settings):
        metrics, curve, drawn = evaluate_seed(focus, mlflow)
        per_seed.append(metrics)
        curves += curve
        first = first or drawn
    summary = {
        "cell": spec.label,
        "budget": {
            "name": "study",
            "rounds": settings.rounds,
            "local_epochs": settings.train.epochs,
            "size_px": settings.model.image_size,
            "lr_decay": settings.train.lr_decay,
        },
        "seeds": list(settings.seeds),
    }
    ivs = {k: mean_ci(m[k] for m in per_seed) for k in ("fogl_accuracy", "base_accuracy", "gain")}
    for key, iv in ivs.items():  # the gain is paired: both runs of a seed share its partition
        summary[key] = {"mean": round(iv.mean, 2), "ci95": _rounded(iv.half_width)}
    for key in ("step1_rounds", "n_clusters", "n_eliminated"):
        summary[key] = round(mean_ci(m[key] for m in per_seed).mean, 2)
    write_json(METRICS, summary | {"per_seed": per_seed})
    with atomic_file(CURVES) as f:  # the mean over the seeds per round
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["round", "base", "fogl"])
        for t in sorted({row[0] for row in curves}):
            at = [row for row in curves if row[0] == t]
            w.writerow([t, *(_rounded(mean_ci(row[k] for row in at).mean) for k in (1, 2))])
    last = first["step1"].rounds[-1]
    where = f"{spec.label} seed {settings.seeds[0]}"
    if last.matrix is not None:
        title = f"{where}: M at the last Step-1 round"
        cross_evaluation_heatmap(last.matrix, last.labels, first["names"], HEATMAP, title=title)
    else:  # FOGL-l exchanges no models: draw the auxiliary profiles it clustered on
        title = f"{where}: auxiliary profiles, last Step-1 round"
        profile_heatmap(last.aux_profile, last.labels, first["names"], HEATMAP, title=title)
    print(
        f"ensemble: {spec.label} over {len(per_seed)} seeds: FOGL "
        f"{summary['fogl_accuracy']['mean']:.2f}% vs base {summary['base_accuracy']['mean']:.2f}%,"
        f" gain {ivs['gain'].text()} points (95% CI, paired by seed)"
    )


def _rounded(x: float) -> float | None:
    return None if math.isnan(x) else round(x, 2)


if __name__ == "__main__":
    run(main)
