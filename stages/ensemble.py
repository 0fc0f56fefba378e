"""Stage `ensemble`: evaluate the FOGL output ensemble of the cluster models on the test set,
compare with the base algorithm, write the focus metrics and plots, log both runs to MLflow.

Writes: reports/metrics.json, reports/focus/curves.csv, reports/figures/focus_cross_evaluation.png
"""

import csv
from dataclasses import asdict, replace
from pathlib import Path

import torch

from fogl.cells import CellResult
from fogl.config import Params
from fogl.federated.evaluation import accuracy, ensemble_accuracy
from fogl.focus import Focus, load_step1
from fogl.io import atomic_file, read_json, write_json
from fogl.method.fogl import cluster_agreement
from fogl.models import build_model
from fogl.models.ensemble import ensemble_from_states
from fogl.plots import cross_evaluation_heatmap, profile_heatmap
from fogl.stage import run

STEP1, STEP2, BASELINE = Path("results/focus/step1"), Path("results/focus/step2"), Path("results/focus/baseline.json")
METRICS, CURVES, HEATMAP = Path("reports/metrics.json"), Path("reports/focus/curves.csv"), Path("reports/figures/focus_cross_evaluation.png")


def main() -> None:
    focus = Focus()
    env, s, spec = focus.env, focus.settings, focus.spec
    step1 = load_step1(STEP1)
    record = read_json(STEP2 / "record.json")
    states = [torch.load(STEP2 / f"cluster{k}.pt", weights_only=True) for k in range(len(record["clusters"]))]
    fogl_acc = ensemble_accuracy(env.model, states, env.test, record["weights"])
    base = read_json(BASELINE)
    names = [r.dominant for r in env.robots]
    history = [asdict(h) for h in step1.history] + record["history"]
    metrics = {
        "cell": spec.label,
        "fogl_accuracy": round(fogl_acc, 2),
        "base_accuracy": round(base["accuracy"], 2),
        "gain": round(fogl_acc - base["accuracy"], 2),
        "step1_rounds": len(step1.history),
        "n_clusters": len(record["clusters"]),
        "n_eliminated": len(record["eliminated"]),
        "clusters": record["clusters"],
        "eliminated": record["eliminated"],
        "cluster_accuracy": [round(accuracy(env.model, st, env.test), 2) for st in states],
        "bytes_down": sum(h["bytes_down"] for h in history),
        "bytes_up": sum(h["bytes_up"] for h in history),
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
        cross_evaluation_heatmap(last.matrix, last.labels, names, HEATMAP, title=f"{spec.label}: M at the last Step-1 round")
    else:  # FOGL-l exchanges no models: draw the auxiliary profiles it clustered on
        profile_heatmap(last.aux_profile, last.labels, names, HEATMAP, title=f"{spec.label}: auxiliary profiles, last Step-1 round")
    tracking = Params.load().section("tracking")
    if tracking.get("mlflow", bool):
        from fogl.tracking import log_cell

        fogl_record = {
            "step1_rounds": len(step1.history), "clusters": record["clusters"], "eliminated": record["eliminated"], "cluster_weights": record["weights"],
            "cluster_accuracy": metrics["cluster_accuracy"], "dominant_categories": names, "step1": [asdict(r) for r in step1.rounds],
        }
        result = CellResult(spec, fogl_acc, history, 0.0, metrics["bytes_down"], metrics["bytes_up"], fogl_record)
        model = ensemble_from_states(lambda: build_model(focus.model_cfg), states, record["weights"])
        files = [STEP2 / f"cluster{k}.pt" for k in range(len(states))]
        log_cell(result, s, stage="ensemble", model_files=files, ensemble_model=model, extra_tags={"focus": "fogl"})
        base_result = CellResult(replace(spec, variant="none"), base["accuracy"], base["history"], 0.0, sum(h["bytes_down"] for h in base["history"]), sum(h["bytes_up"] for h in base["history"]))
        log_cell(base_result, s, stage="baseline", extra_tags={"focus": "baseline"})
    print(f"ensemble: {spec.label} {fogl_acc:.2f}% vs base {base['accuracy']:.2f}% ({metrics['n_clusters']} clusters, {metrics['n_eliminated']} eliminated, Step 1 {metrics['step1_rounds']} rounds)")


if __name__ == "__main__":
    run(main)
