"""The whole pipeline, tiny: `dvc repro` through the tables, `dvc exp run -S r=0.75`, and the
MLflow store read back through a real `mlflow server` on 127.0.0.1 (REST API)."""

import csv
import json

import pytest

from fogl.experiments.paper import TABLES
from fogl.tracking import rest, served_store

from .e2e import copy_built_repo, run, stage_env

pytestmark = pytest.mark.slow


def test_tiny_pipeline_end_to_end(tiny_pipeline_repo, tmp_path):
    repo = copy_built_repo(tiny_pipeline_repo, tmp_path / "repo")  # `dvc repro` ran there

    # the five tables, in the paper's layout (long CSV: mean, ci95, n_seeds)
    for table in TABLES:
        with (repo / "reports" / "tables" / f"table{table.number}.csv").open() as f:
            rows = list(csv.DictReader(f))
        assert [(r["algorithm"], r["column"]) for r in rows] == [
            (row, c.name) for row in table.rows for c in table.columns
        ]
        for r in rows:
            if r["mean"] == "-":
                assert r["n_seeds"] == "0"
                continue
            assert 0.0 <= float(r["mean"]) <= 100.0 and r["n_seeds"] == "1" and r["ci95"] == ""
        tex = (repo / "reports" / "tables" / f"table{table.number}.tex").read_text()
        assert tex.startswith("\\begin{table}")
        md = (repo / "reports" / "tables" / f"table{table.number}.md").read_text()
        assert "| Algorithm |" in md and "test images" in md
    claims = json.loads((repo / "reports" / "tables" / "claims.json").read_text())
    assert all(c["n_seeds"] + len(c["left_out"]) == 1 for c in claims)  # a seed used or named
    assert {c["verdict"] for c in claims} == {"inconclusive"}  # one seed decides nothing
    assert {c["holm_verdict"] for c in claims if c["family"]} == {"inconclusive"}
    assert [c["id"] for c in claims if c["aa_check"]] == ["AA.IID", "AA.r=1.0"]
    assert sum(c["family"] for c in claims) == 22
    # the DVC outputs hold no wall times (same params, same bytes); those go beside them
    for table in ("table2", "table3"):
        records = json.loads((repo / "results" / "cells" / table / "cells.json").read_text())
        assert records["cells"] and all("seconds" not in c for c in records["cells"])
        timing = json.loads((repo / "results" / "timing" / f"{table}.json").read_text())
        assert set(timing) == {f"{c['cell']}|seed={c['seed']}" for c in records["cells"]}
        # every run is scored on the split's test images and the held-out views (one view of
        # each of the 184 robot-category instances here)
        split = json.loads((repo / "data" / "shards" / "seed-0" / "shards.json").read_text())
        assert {c["n_test"] for c in records["cells"]} == {len(split["test"]) + 184}
    side = (repo / "reports" / "tables" / "paper_vs_ours.md").read_text()
    assert "The paper's claims, checked" in side and "92.16" in side
    assert "| fogl-fedavg r=1 |" in (repo / "reports" / "tables" / "fogl_summary.md").read_text()
    assert (repo / "reports" / "tables" / "learning_curves.png").stat().st_size > 0
    metrics = json.loads((repo / "reports" / "metrics.json").read_text())
    assert metrics["seeds"] == [0] and len(metrics["per_seed"]) == 1
    assert metrics["gain"]["ci95"] is None  # no interval from one seed
    for key in ("step1_rounds", "n_clusters", "eliminated", "ari_category"):
        assert key in metrics["per_seed"][0]

    # a variant reruns only the focus path
    out = run(["dvc", "exp", "run", "-S", "r=0.75"], repo, timeout=900).stdout
    assert "Running stage 'partition'" in out and "Running stage 'step1'" in out
    assert "Running stage 'cells@" not in out and "Running stage 'tables'" not in out
    shown = json.loads(run(["dvc", "exp", "show", "--json"], repo).stdout)
    assert "0.75" in json.dumps(shown)
    alone = json.loads((repo / "reports" / "metrics.json").read_text())["per_seed"][0]

    # the focus experiment over two seeds (side by side, two workers): the gain's interval,
    # paired by seed; seed 0 comes out as it did alone, in this process
    run(["dvc", "exp", "run", "ensemble", "-S", "study_budget.seeds=[0,1]"], repo, timeout=900)
    metrics = json.loads((repo / "reports" / "metrics.json").read_text())
    assert metrics["seeds"] == [0, 1] and [m["seed"] for m in metrics["per_seed"]] == [0, 1]
    assert metrics["per_seed"][0] == alone
    for key in ("fogl_accuracy", "base_accuracy", "gain"):
        assert set(metrics[key]) == {"mean", "ci95"} and metrics[key]["ci95"] >= 0.0
    gains = [m["fogl_accuracy"] - m["base_accuracy"] for m in metrics["per_seed"]]
    assert metrics["gain"]["mean"] == pytest.approx(sum(gains) / 2, abs=0.011)
    assert sorted(p.name for p in (repo / "results" / "focus" / "step2").iterdir()) == [
        "seed-0",
        "seed-1",
    ]

    # MLflow: a real server over the store, read through its REST API
    with served_store(repo / "mlflow.db", cwd=repo, env=stage_env(repo)) as base:
        exp = rest(base, "experiments/get-by-name?experiment_name=fogl")["experiment"]
        runs = []
        token = None
        while True:
            page = rest(
                base,
                "runs/search",
                {
                    "experiment_ids": [exp["experiment_id"]],
                    "max_results": 1000,
                    **({"page_token": token} if token else {}),
                },
            )
            runs += page.get("runs", [])
            token = page.get("next_page_token")
            if not token:
                break
        names = [r["info"]["run_name"] for r in runs]
        cells = [r for r in runs if any(t["key"] == "cell" for t in r["data"].get("tags", []))]
        assert (
            len({n for n in names if "|" in n}) >= 230
        )  # every cell of the sweep (and the focus runs)
        fogl_run = next(
            r for r in cells if r["info"]["run_name"].startswith("fogl-fedavg|r=1|server=none")
        )
        history = rest(
            base,
            f"metrics/get-history?run_id={fogl_run['info']['run_id']}&metric_key=test_accuracy",
        )["metrics"]
        assert [m["step"] for m in history] == [1, 2]
        files = {
            f["path"]
            for f in rest(base, f"artifacts/list?run_id={fogl_run['info']['run_id']}")["files"]
        }
        assert {"history.json", "step1.json", "cross_evaluation.png", "models"} <= files
        children = [
            r
            for r in runs
            if any(
                t["key"] == "mlflow.parentRunId" and t["value"] == fogl_run["info"]["run_id"]
                for t in r["data"].get("tags", [])
            )
        ]
        assert "step1" in {c["info"]["run_name"] for c in children} and any(
            c["info"]["run_name"].startswith("step2-cluster") for c in children
        )
        tags = {t["key"]: t["value"] for t in fogl_run["data"]["tags"]}
        assert tags["dvc_stage"].startswith("cells@") and len(tags["git_commit"]) == 40
        focus = [r for r in runs if any(t["key"] == "focus" for t in r["data"].get("tags", []))]
        assert any(
            any(t["key"] == "dvc_exp_name" and t["value"] for t in r["data"]["tags"]) for r in focus
        )
