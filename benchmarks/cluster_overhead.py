"""What running the cells on a Ray cluster costs over the local pool, written to
reports/cluster_overhead.md (with the machine and the command).

On the tiny pipeline (tests/e2e.py's, built in a temporary folder unless ``--repo`` names one
built with this code), one table stage from an empty cell cache, side by side:

1. the local pool, ``compute.workers`` 2;
2. ``compute.backend: ray`` on a loopback cluster of two one-CPU nodes (the same parallelism),
   counted from the stage's start (joining the cluster and starting its workers included);

and on that cluster, the cost of one Ray task: a task that does nothing, run one at a time
(latency) and many at once (throughput). Both backends must write the same cells.json. Last,
``dvc exp run -S compute.backend=ray`` of the whole tiny pipeline on the cluster, from an empty
cell cache: the stages DVC reran, and whether every table's cells and models, the tables and the
focus metrics are the bytes the local pool's ``dvc repro`` wrote.

    python benchmarks/cluster_overhead.py [--repeats 3] [--repo PATH]
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the tests' tiny pipeline

from fogl.cli import stop_on_signals  # noqa: E402
from fogl.experiments.loopback_cluster import LoopbackCluster  # noqa: E402
from fogl.reporting.measurement import machine  # noqa: E402
from tests.e2e import built_tiny_pipeline, stage_env  # noqa: E402

TABLE = "table2"
OUT = ROOT / "reports" / "cluster_overhead.md"


def _set_backend(repo: Path, backend: str, address: str) -> None:
    params = yaml.safe_load((repo / "params.yaml").read_text())
    params["compute"] |= {"backend": backend, "ray_address": address, "workers": 2}
    (repo / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))


def time_stage(repo: Path) -> tuple[float, str]:
    """Wall seconds of the table stage from an empty cell cache, and its cells.json digest."""
    shutil.rmtree(repo / ".fogl-cache", ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "stages/cells.py", TABLE],
        cwd=repo,
        env=stage_env(repo),
        check=True,
        capture_output=True,
    )
    seconds = time.perf_counter() - t0
    cells = repo / "results" / "cells" / TABLE / "cells.json"
    return seconds, hashlib.sha256(cells.read_bytes()).hexdigest()


def outputs(repo: Path) -> dict[str, str]:
    """Digest of every file of the tables' cells and models, the tables and the focus metrics."""
    files = [repo / "reports" / "metrics.json"]
    for folder in ("results/cells", "results/models", "reports/tables"):
        files += sorted(p for p in (repo / folder).rglob("*") if p.is_file())
    return {str(f.relative_to(repo)): hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def exp_run_on(repo: Path, address: str, before: dict[str, str]) -> tuple[list[str], int, int]:
    """``dvc exp run -S compute.backend=ray`` from an empty cell cache: (the stages DVC ran,
    files compared, files that differ from ``before``, the local pool's)."""
    subprocess.run(["git", "checkout", "params.yaml"], cwd=repo, check=True)
    shutil.rmtree(repo / ".fogl-cache", ignore_errors=True)
    proc = subprocess.run(
        ["dvc", "exp", "run", "-S", "compute.backend=ray", "-S", f"compute.ray_address={address}"],
        cwd=repo,
        env=stage_env(repo),
        check=True,
        capture_output=True,
        text=True,
    )
    ran = [
        line.split("'")[1] for line in proc.stdout.splitlines() if line.startswith("Running stage")
    ]
    after = outputs(repo)
    return ran, len(before), sum(after.get(k) != v for k, v in before.items())


def task_overhead(address: str, n: int = 200) -> tuple[float, float]:
    """(seconds a task one at a time, seconds a task with ``n`` submitted at once)."""
    import ray

    warnings.filterwarnings("ignore", "Tip: In future versions of Ray", FutureWarning)
    ray.init(address=address, logging_level="ERROR", log_to_driver=False)
    try:
        noop = ray.remote(num_cpus=1)(lambda: None)
        ray.get([noop.remote() for _ in range(4)])  # the workers started
        t0 = time.perf_counter()
        for _ in range(n // 4):
            ray.get(noop.remote())
        latency = (time.perf_counter() - t0) / (n // 4)
        t0 = time.perf_counter()
        ray.get([noop.remote() for _ in range(n)])
        throughput = (time.perf_counter() - t0) / n
    finally:
        ray.shutdown()
    return latency, throughput


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--repo", type=Path, help="a tiny pipeline built with this code")
    args = ap.parse_args()
    stop_on_signals()  # SIGTERM unwinds too: the loopback cluster's nodes are stopped
    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        repo = args.repo or built_tiny_pipeline(Path(tmp) / "repo")
        n_cells = len(
            yaml.safe_load((repo / "results/cells" / TABLE / "cells.json").read_text())["cells"]
        )
        local_outputs = outputs(repo)  # what the local pool's dvc repro wrote
        walls: dict[str, list[float]] = {"local": [], "ray": []}
        digests = set()
        with LoopbackCluster(nodes=2, cpus=1) as cluster:
            for _ in range(args.repeats):
                for backend in walls:
                    _set_backend(repo, backend, cluster.address)
                    seconds, digest = time_stage(repo)
                    walls[backend].append(seconds)
                    digests.add(digest)
                    print(f"{backend}: {seconds:.1f} s", flush=True)
            latency, throughput = task_overhead(cluster.address)
            ran, n_files, differ = exp_run_on(repo, cluster.address, local_outputs)
    local, ray_ = (statistics.median(walls[b]) for b in ("local", "ray"))
    per_cell = (ray_ - local) / n_cells
    minutes = (time.perf_counter() - t_start) / 60
    lines = [
        "# The cells on a Ray cluster: overhead over the local pool",
        "",
        f"Command: `python benchmarks/cluster_overhead.py --repeats {args.repeats}"
        + (f" --repo {args.repo}` (a tiny pipeline built with this code)" if args.repo else "`")
        + f" ({minutes:.0f} min on {machine()}).",
        "",
        f"The tiny pipeline's `cells@{TABLE}` ({n_cells} cells, 16 px, one seed) from an empty "
        "cell cache, wall time of the stage process, median of "
        f"{args.repeats} (all runs in brackets):",
        "",
        "| backend | stage wall (s) | per cell (s) |",
        "|---|---|---|",
        f"| local pool, 2 workers | {local:.1f} ({', '.join(f'{s:.1f}' for s in walls['local'])})"
        f" | {local / n_cells:.2f} |",
        f"| Ray, loopback cluster of 2 one-CPU nodes | {ray_:.1f} "
        f"({', '.join(f'{s:.1f}' for s in walls['ray'])}) | {ray_ / n_cells:.2f} |",
        "",
        f"Ray over the local pool: {ray_ - local:+.1f} s a stage, {per_cell:+.2f} s a cell "
        "(joining the cluster, shipping the `fogl` package and starting the nodes' workers "
        "included, spread over the cells). Both wrote the same cells.json: "
        f"{'yes' if len(digests) == 1 else 'NO'}.",
        "",
        f"One Ray task that does nothing on that cluster: {latency * 1000:.1f} ms one at a time "
        f"(submit and fetch), {throughput * 1000:.2f} ms each with 200 submitted at once. A "
        "cell of either budget takes tens of seconds to minutes "
        "(reports/sweep_cost.md), so neither is visible in a real sweep.",
        "",
        "`dvc exp run -S compute.backend=ray -S compute.ray_address=<the cluster>` of the whole "
        f"tiny pipeline from an empty cell cache ran {', '.join(f'`{r}`' for r in ran)}; of the "
        f"{n_files} files of the tables' cells and models, the tables and the focus metrics, "
        f"{differ} differ from the local pool's `dvc repro`."
        + (
            " (DVC did not rerun `tables`: its inputs were the same bytes.)"
            if "tables" not in ran
            else ""
        ),
        "",
    ]
    OUT.write_text("\n".join(lines))
    print(f"cluster overhead: Ray {per_cell:+.2f} s a cell over the local pool -> {OUT}")


if __name__ == "__main__":
    main()
