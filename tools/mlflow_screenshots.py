"""Screenshots of the MLflow UI for the README: the runs of the pipeline's store, one FOGL cell
with its nested Step-1 / Step-2 runs, its curves and its cross-evaluation heatmap.

Needs a headless Chromium (Debian: `apt-get install chromium`). Run from the repository root
after `dvc repro`:

    python tools/mlflow_screenshots.py [--store mlflow.db] [--out reports/figures]

It starts `mlflow server` on a free 127.0.0.1 port, finds the runs through the REST API, and has
Chromium render each page to a PNG.
"""

from __future__ import annotations

import argparse
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rest(base: str, path: str, body: dict) -> dict:
    req = urllib.request.Request(f"{base}/api/2.0/mlflow/{path}", json.dumps(body).encode(), {"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())


def wait_for(base: str, seconds: float = 90.0) -> None:
    t0 = time.time()
    while time.time() - t0 < seconds:
        try:
            urllib.request.urlopen(f"{base}/health", timeout=2)
            return
        except OSError:
            time.sleep(1)
    raise RuntimeError(f"mlflow server at {base} did not answer within {seconds:.0f} s")


def shoot(browser: str, url: str, png: Path, size=(1600, 1000), wait_ms: int = 20000) -> None:
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([browser, *FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={wait_ms}", f"--screenshot={png}", url], check=True, capture_output=True, timeout=180)
    print(f"mlflow_screenshots: {png}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--store", default="mlflow.db")
    ap.add_argument("--out", default="reports/figures")
    ap.add_argument("--browser", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = ap.parse_args()
    store = Path(args.store).resolve()
    if not store.is_file():
        sys.exit(f"{store}: no MLflow store (run dvc repro first)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    server = subprocess.Popen([sys.executable, "-m", "mlflow", "server", "--backend-store-uri", f"sqlite:///{store}", "--host", "127.0.0.1", "--port", str(port), "--workers", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_for(base)
        with urllib.request.urlopen(f"{base}/api/2.0/mlflow/experiments/get-by-name?experiment_name=fogl", timeout=30) as r:
            exp = json.loads(r.read())["experiment"]["experiment_id"]
        runs = rest(base, "runs/search", {"experiment_ids": [exp], "filter": "tags.dvc_stage = 'cells@table2' and params.`cell.variant` = 'fogl' and params.`cell.method` = 'fedavg' and params.`cell.r` = '1.0'", "max_results": 5})["runs"]
        if not runs:
            runs = rest(base, "runs/search", {"experiment_ids": [exp], "filter": "params.`cell.variant` = 'fogl'", "max_results": 5})["runs"]
        run_id = runs[0]["info"]["run_id"]
        shoot(args.browser, f"{base}/#/experiments/{exp}/runs", out / "mlflow_runs.png")
        shoot(args.browser, f"{base}/#/experiments/{exp}/runs/{run_id}", out / "mlflow_fogl_run.png")
        shoot(args.browser, f"{base}/#/experiments/{exp}/runs/{run_id}/model-metrics", out / "mlflow_fogl_metrics.png", wait_ms=90000)  # charts load last
        shoot(args.browser, f"{base}/#/experiments/{exp}/runs/{run_id}/artifacts/cross_evaluation.png", out / "mlflow_fogl_heatmap.png")
    finally:
        server.terminate()
        server.wait(timeout=30)


if __name__ == "__main__":
    main()
