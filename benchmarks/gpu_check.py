"""The GPU checks, as one short script: the CUDA tests, the stacked cohort's images/s and peak
memory at the paper's scale against a bare PyTorch loop of one model, what deterministic kernels
cost, one paper-scale cell and default-scale cells timed, and the five tables' wall time at the
paper's scale estimated from them. Writes gpu_check.md and gpu_check.json to --out.

    python benchmarks/gpu_check.py --out reports/gpu        # on a CUDA machine (a few minutes)
    python benchmarks/gpu_check.py --out /tmp/g --quick --device cpu   # a smoke run of the code

Needs no prepared data: it renders the synthetic Cornell-layout set and prepares it at both
scales in a temporary folder. The paper's scale is profiles/paper.yaml on top of params.yaml.
A cell longer than --cell-seconds is run for fewer rounds and extrapolated (rounds cost alike),
and the report says so.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # before cuBLAS starts: determinism

import torch  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fogl.config import DataConfig, GenerateConfig, Params, working_size  # noqa: E402
from fogl.data.prepare import prepare_cornell_folder  # noqa: E402
from fogl.data.prepared import write_prepared  # noqa: E402
from fogl.data.synthetic import write_synthetic_cornell  # noqa: E402
from fogl.experiments import CellSpec, Datasets, build_run  # noqa: E402
from fogl.experiments.paper import sweep_groups  # noqa: E402
from fogl.experiments.settings import Settings  # noqa: E402


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


BENCH = _module(ROOT / "benchmarks" / "run.py")  # the bare loop and our round's throughput
PROFILE = _module(ROOT / "tools" / "run_profile.py")
QUICK = {  # the --quick smoke run: tiny sizes (the tables' cells run at the sweep budget)
    "sweep_budget.rounds": 2,
    "sweep_budget.local_epochs": 1,
    "regressors.local_epochs": 1,
    "sweep_budget.size_px": 32,
    "model.channel_size": 8,
    "model.resnet50_input_px": 32,
}


def sync(device: str) -> None:
    if device == "cuda":
        torch.cuda.synchronize()


def prepared_cornell(raw: Path, out: Path, p: Params) -> Path:
    """The synthetic Cornell-layout set prepared at ``p``'s sweep budget size into ``out``."""
    data, size = DataConfig.from_params(p), working_size(p, "sweep")
    crop = p.section("prepare").get("cornell_crop_px", int)
    prep = prepare_cornell_folder(raw, crop, size, data.category_map)
    meta = {
        "source": str(raw),
        "crop_px": crop,
        "size_px": size,
        "images": len(prep["rgb"]),
        "counts": prep["counts"],
    }
    write_prepared(out, prep["rgb"], prep["depth"], prep["rectangles"], prep["index"], meta)
    return out


def timed_cell(spec: CellSpec, settings: Settings, data: Datasets, device: str) -> float:
    t0 = time.perf_counter()
    build_run(spec, settings, data).execute()
    sync(device)
    return time.perf_counter() - t0


def cell_seconds(spec, params: Params, data, device, budget: float) -> dict:
    """A cell's wall time. Past ``budget`` seconds (judged from a 2-round run) it runs fewer
    rounds, and the rounds it skips are added at the measured cost of a round."""
    full = Settings.from_params(params, "sweep").for_backbone(spec.backbone)

    def timed(n: int) -> float:  # the cell at n rounds (Step 1 capped by its rule)
        over = {"sweep_budget.rounds": n}
        settings = Settings.from_params(params.with_overrides(over), "sweep")
        return timed_cell(spec, settings, data, device)

    two = timed(2)
    run = full.rounds if two / 2 * full.rounds <= budget else max(3, int(2 * budget / two))
    t = timed(run) if run > 2 else two
    per_round = (t - two) / (run - 2) if run > 2 else two / 2
    return {
        "cell": spec.label,
        "backbone": spec.backbone,
        "rounds": full.rounds,
        "rounds_run": run,
        "seconds": t + per_round * (full.rounds - run),
        "extrapolated": run < full.rounds,
    }


def cohort_round(settings: Settings, data: Datasets, device: str, deterministic: bool) -> dict:
    """Images/s of one round of the stacked cohort (20 robots) and its peak GPU memory."""
    torch.use_deterministic_algorithms(deterministic)
    env = build_run(CellSpec("fedavg", 1.0), settings, data).env
    BENCH.our_throughput(settings, env, cohort=True)  # warm-up: kernel choice, allocator
    if device == "cuda":
        torch.cuda.reset_peak_memory_stats()
    img_s = BENCH.our_throughput(settings, env, cohort=True)
    peak = torch.cuda.max_memory_allocated() / 2**30 if device == "cuda" else float("nan")
    return {"img_s": img_s, "peak_gib": peak, "robots": len(env.robots), "env": env}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--device", default="cuda", choices=("cuda", "cpu"))
    ap.add_argument("--quick", action="store_true", help="tiny sizes: checks the code only")
    ap.add_argument("--cell-seconds", type=float, default=90.0)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    res: dict = {
        "device": torch.cuda.get_device_name() if args.device == "cuda" else "cpu",
        "torch": torch.__version__,
        "quick": args.quick,
    }

    t0 = time.perf_counter()
    tests = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rs", "tests/test_cuda.py"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    res["cuda_tests"] = {
        "exit": tests.returncode,
        "tail": tests.stdout.strip().splitlines()[-1],
        "seconds": time.perf_counter() - t0,
    }
    print("CUDA tests:", res["cuda_tests"]["tail"], flush=True)

    base = Params.load(ROOT / "params.yaml").with_overrides({"compute.device": args.device})
    paper = base.with_overrides(
        PROFILE.flatten(yaml.safe_load((ROOT / "profiles/paper.yaml").read_text())), "paper"
    )
    if args.quick:
        paper = paper.with_overrides(QUICK, "quick")
    with tempfile.TemporaryDirectory() as tmp:
        raw, gen = Path(tmp) / "raw", GenerateConfig.from_params(base)
        write_synthetic_cornell(raw, gen.seed, gen.cornell_views_per_object, os.cpu_count() or 1)
        data = {
            name: Datasets.load(prepared_cornell(raw, Path(tmp) / name, p))
            for name, p in (("paper", paper), ("default", base))
        }

        settings = Settings.from_params(paper, "sweep")
        for det in (True, False):
            fixed = paper.with_overrides({"compute.deterministic": det})
            c = cohort_round(Settings.from_params(fixed, "sweep"), data["paper"], args.device, det)
            res[f"cohort_{'deterministic' if det else 'nondeterministic'}"] = {
                k: v for k, v in c.items() if k != "env"
            }
            print(f"cohort (deterministic={det}): {c['img_s']:.0f} img/s", flush=True)
        torch.use_deterministic_algorithms(settings.deterministic)
        res["bare_img_s"] = BENCH.bare_loop_throughput(settings, c["env"])
        print(f"bare loop: {res['bare_img_s']:.0f} img/s", flush=True)

        res["paper_cells"] = [
            cell_seconds(
                CellSpec("fedavg", 1.0, backbone=b),
                paper,
                data["paper"],
                args.device,
                args.cell_seconds,
            )
            for b in ("grconvnet", "resnet50")
        ]
        default_specs = (
            CellSpec("fedavg", 1.0),
            CellSpec("fedavg", 1.0, variant="fogl"),
            CellSpec("feddf", 1.0, variant="fogl-l", scenario="cornell"),
        )
        res["default_cells"] = [
            {
                "cell": s.label,
                "seconds": timed_cell(
                    s, Settings.from_params(base, "sweep"), data["default"], args.device
                ),
            }
            for s in default_specs
        ]
    cells = [c for group in sweep_groups(settings.seeds).values() for c in group]
    per = {c["backbone"]: c["seconds"] for c in res["paper_cells"]}
    grconv = sum(c.backbone == "grconvnet" for c in cells)
    hours = (grconv * per["grconvnet"] + (len(cells) - grconv) * per["resnet50"]) / 3600
    res["tables_estimate"] = {"cells": len(cells), "grconvnet_cells": grconv, "hours": hours}
    res["seconds"] = time.perf_counter() - t0
    (args.out / "gpu_check.json").write_text(json.dumps(res, indent=2))
    (args.out / "gpu_check.md").write_text(report(res))
    print(f"gpu_check: {res['seconds']:.0f} s, report in {args.out}/gpu_check.md")


def _cell(c: dict) -> str:
    return f"`{c['cell']}`".replace("|", "\\|")  # a pipe would end the table cell


def _gib(x: float) -> str:
    return "n/a" if x != x else f"{x:.1f} GiB"  # NaN: not measured (no GPU)


def report(r: dict) -> str:
    det, nondet = r["cohort_deterministic"], r["cohort_nondeterministic"]
    est = r["tables_estimate"]
    lines = [
        f"# GPU check on {r['device']} (torch {r['torch']})" + " - smoke run" * r["quick"],
        "",
        "Command: `python benchmarks/gpu_check.py --out DIR` (all figures below come from it).",
        "",
        f"CUDA tests (tests/test_cuda.py): `{r['cuda_tests']['tail']}`",
        "",
        "| paper scale (profiles/paper.yaml) | images/s | peak GPU memory |",
        "|---|---|---|",
        f"| stacked cohort of {det['robots']} robots, deterministic kernels | {det['img_s']:.0f} "
        f"| {_gib(det['peak_gib'])} |",
        f"| the same, non-deterministic kernels | {nondet['img_s']:.0f} | "
        f"{_gib(nondet['peak_gib'])} |",
        f"| bare PyTorch loop, one model, same batch | {r['bare_img_s']:.0f} | |",
        "",
        f"Deterministic kernels cost {100 * (1 - det['img_s'] / nondet['img_s']):.0f} % of the "
        "cohort's throughput. The cohort trains "
        f"{det['img_s'] / r['bare_img_s']:.2f}x as many images per second as the bare loop "
        "(augmentation and target encoding included in the cohort, not in the bare loop).",
        "",
        "| cell | scale | wall time |",
        "|---|---|---|",
    ]
    for c in r["paper_cells"]:
        how = f" (extrapolated from {c['rounds_run']} of {c['rounds']} rounds)" * c["extrapolated"]
        lines.append(f"| {_cell(c)} | paper | {c['seconds']:.0f} s{how} |")
    lines += [f"| {_cell(c)} | default | {c['seconds']:.1f} s |" for c in r["default_cells"]]
    lines += [
        "",
        f"All five tables at the paper's scale on this one GPU: about **{est['hours']:.1f} h** "
        f"({est['cells']} cells over the seeds; the {est['grconvnet_cells']} GR-ConvNet cells "
        "at the FedAvg cell's time, the others at the ResNet-50 cell's. FOGL cells add their "
        "cross-evaluations, which this estimate leaves out; one worker per GPU divides it).",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
