"""Screenshots of the MLflow UI for docs/pipeline.md: the runs of the pipeline's store, one FOGL
cell with its nested Step-1 / Step-2 runs, its curves and its cross-evaluation heatmap.

Needs a headless Chromium (Debian: `apt-get install chromium`). Run from the repository root
after `dvc repro`:

    python tools/mlflow_screenshots.py [--store mlflow.db] [--out reports/figures]

It serves the store with `fogl.tracking.served_store` (a free 127.0.0.1 port), finds the runs
through the REST API, and has Chromium render each page to a PNG.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from fogl.tracking import rest, served_store

ROOT = Path(__file__).resolve().parents[1]

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]


def shoot(browser: str, url: str, png: Path, size=(1600, 1000), wait_ms: int = 20000) -> None:
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                browser,
                *FLAGS,
                f"--user-data-dir={profile}",
                f"--window-size={size[0]},{size[1]}",
                f"--virtual-time-budget={wait_ms}",
                f"--screenshot={png}",
                url,
            ],
            check=True,
            capture_output=True,
            timeout=180,
        )
    print(f"mlflow_screenshots: {png}")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--store", default="mlflow.db")
    ap.add_argument("--out", default="reports/figures")
    ap.add_argument("--browser", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = ap.parse_args()
    store = Path(args.store).resolve()
    if not store.is_file():
        sys.exit(f"{store}: no MLflow store (run dvc repro first)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with served_store(store) as base:
        exp = rest(base, "experiments/get-by-name?experiment_name=fogl")["experiment"][
            "experiment_id"
        ]
        runs = rest(
            base,
            "runs/search",
            {
                "experiment_ids": [exp],
                "filter": (
                    "tags.dvc_stage = 'cells@table2' and params.`cell.variant` = 'fogl' "
                    "and params.`cell.method` = 'fedavg' and params.`cell.r` = '1.0'"
                ),
                "max_results": 5,
            },
        )["runs"]
        if not runs:
            runs = rest(
                base,
                "runs/search",
                {
                    "experiment_ids": [exp],
                    "filter": "params.`cell.variant` = 'fogl'",
                    "max_results": 5,
                },
            )["runs"]
        run_id = runs[0]["info"]["run_id"]
        shoot(args.browser, f"{base}/#/experiments/{exp}/runs", out / "mlflow_runs.png")
        shoot(
            args.browser, f"{base}/#/experiments/{exp}/runs/{run_id}", out / "mlflow_fogl_run.png"
        )
        shoot(
            args.browser,
            f"{base}/#/experiments/{exp}/runs/{run_id}/model-metrics",
            out / "mlflow_fogl_metrics.png",
            wait_ms=90000,
        )  # charts load last
        shoot(
            args.browser,
            f"{base}/#/experiments/{exp}/runs/{run_id}/artifacts/cross_evaluation.png",
            out / "mlflow_fogl_heatmap.png",
        )


if __name__ == "__main__":
    main()
