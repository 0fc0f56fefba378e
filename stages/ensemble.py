"""Stage `ensemble`: evaluate the FOGL output ensemble of the cluster models on the test set,
compare with the base algorithm, write the focus metrics and plots, log both runs to MLflow.

Reads: the focus params, the simulation sections and tracking.mlflow; data/shards and the
baseline, step1 and step2 outputs
Writes: reports/metrics.json, reports/focus/curves.csv, reports/figures/focus_cross_evaluation.png
"""

import csv
from dataclasses import asdict, replace
from pathlib import Path

import torch

from fogl.cli import run
from fogl.config import Params
from fogl.experiments.focus import focus_run, focus_settings, load_step1
from fogl.experiments.run import fogl_record
from fogl.experiments.spec import CellResult
from fogl.federated.evaluation import ensemble_accuracy
from fogl.io import atomic_file, read_json, write_json
from fogl.method.fogl import FoglResult, cluster_agreement
from fogl.models import build_model
from fogl.models.ensemble import ensemble_from_states
from fogl.reporting.figures import cross_evaluation_heatmap, profile_heatmap

STEP1, STEP2 = Path("results/focus/step1"), Path("results/focus/step2")
BASELINE = Path("results/focus/baseline.json")
METRICS, CURVES = Path("reports/metrics.json"), Path("reports/focus/curves.csv")
HEATMAP = Path("reports/figures/focus_cross_evaluation.png")


def read_params(p: Params):
    return (*focus_settings(p), p.section("tracking").get("mlflow", bool))


def main() -> None:
    spec, settings, mlflow = read_params(Params.load())
    focus = focus_run(spec, settings)
    env = focus.env
    step1 = load_step1(STEP1)
    step2 = read_json(STEP2 / "record.json")
    files = [STEP2 / f"cluster{k}.pt" for k in range(len(step2["clusters"]))]
    states = [torch.load(f, weights_only=True) for f in files]
    history = [asdict(h) for h in step1.history] + step2["history"]
    res = FoglResult(
        history,
        len(step1.history),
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
    base = read_json(BASELINE)
    names = record["dominant_categories"]
    metrics = {
        "cell": spec.label,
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
    write_json(METRICS, metrics)
    base_by_round = {h["round"]: h["accuracy"] for h in base["history"]}
    with atomic_file(CURVES) as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["round", "base", "fogl"])
        for h in history:
            w.writerow([h["round"] + 1, base_by_round.get(h["round"]), h["accuracy"]])
    last = step1.rounds[-1]
    if last.matrix is not None:
        title = f"{spec.label}: M at the last Step-1 round"
        cross_evaluation_heatmap(last.matrix, last.labels, names, HEATMAP, title=title)
    else:  # FOGL-l exchanges no models: draw the auxiliary profiles it clustered on
        title = f"{spec.label}: auxiliary profiles, last Step-1 round"
        profile_heatmap(last.aux_profile, last.labels, names, HEATMAP, title=title)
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
    print(
        f"ensemble: {spec.label} {fogl_acc:.2f}% vs base {base['accuracy']:.2f}% "
        f"({metrics['n_clusters']} clusters, "
        f"{metrics['n_eliminated']} eliminated, Step 1 {metrics['step1_rounds']} rounds)"
    )


if __name__ == "__main__":
    run(main)
