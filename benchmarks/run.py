"""Benchmarks, side by side in one run, written to reports/benchmarks.md (with the machine and
the commands). Run from the repository root after `dvc repro` has prepared the data:

    python benchmarks/run.py            # everything (Flower only if flwr[simulation] is installed)
    python benchmarks/run.py --quick    # fewer rounds (a smoke run)

1. our round loop versus a naive reference loop written the way common FL research code does it
   (deepcopy per client, a DataLoader that decodes the Cornell files, evaluation in train mode
   under no_grad) on the same FedAvg cell;
2. our engine versus Flower's simulation engine on the same FedAvg cell (optional extra);
3. orchestration overhead: our training throughput versus a bare PyTorch loop of the same model
   and batch size;
4. scaling: wall time per round for N = 10, 20, 40 robots, and cross-evaluation cost versus N.
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from fogl.config import Params
from fogl.data.augment import network_input
from fogl.data.cornell import index_cornell, read_cornell_image
from fogl.data.prepared import prepare_image
from fogl.experiments import CellSpec, Datasets, build_run
from fogl.experiments.run import partition_for
from fogl.experiments.settings import Settings
from fogl.federated.algorithms import make_strategy
from fogl.federated.data import GraspData
from fogl.federated.environment import Schedule, initial_state
from fogl.federated.fleet import evaluate_on_robots
from fogl.federated.loop import run_rounds
from fogl.federated.messages import EvaluationRequest
from fogl.federated.robot import Robot
from fogl.federated.training import forward_precision, make_optimizer
from fogl.grasp import correct_flags, grasps_to_rectangles
from fogl.reporting.figures import save_figure
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]

OUT = ROOT / "reports" / "benchmarks.md"
FIG = ROOT / "reports" / "figures" / "benchmark_scaling.png"


def setup(r: float, rounds: int | None = None, backbone: str = "grconvnet"):
    """(settings, prepared Cornell set, partition at ``r``, environment) of a FedAvg run built
    from params.yaml (the cells' own :func:`fogl.experiments.build_run`); ``rounds`` overrides
    sweep_budget.rounds."""
    overrides = {"sweep_budget.rounds": rounds} if rounds else None
    settings = Settings.load(ROOT / "params.yaml", overrides, budget="sweep")
    data = Datasets.load(ROOT / "data/prepared/sweep/cornell")
    run = build_run(CellSpec("fedavg", r, backbone=backbone), settings, data)
    return (
        run.settings,
        data.cornell,
        partition_for(data.cornell, run.settings.partition, r),
        run.env,
    )


# ----------------------------------------------------------------------------- 1. naive loop


class CornellFiles(torch.utils.data.Dataset):
    """The usual research-code dataset: decode the PNG and TIFF and crop/resize on every access."""

    def __init__(self, root: Path, image_ids, crop: int, size: int, augment: bool, seed: int):
        index = {im.image_id: im for im in index_cornell(root)}
        self.images = [index[i] for i in image_ids]
        self.crop, self.size, self.augment = crop, size, augment
        self.rng = np.random.default_rng(seed)

    def __len__(self):
        return len(self.images)

    def __getitem__(self, i):
        import cv2

        sample = read_cornell_image(self.images[i])
        rgb, depth, rects = prepare_image(
            sample["rgb"], sample["depth"], sample["positives"], self.crop, self.size
        )
        x = network_input(rgb[None], depth[None])[0]
        if self.augment:  # per-sample OpenCV rotation, as such loaders do
            angle = float(self.rng.uniform(-180, 180))
            m = cv2.getRotationMatrix2D(((self.size - 1) / 2, (self.size - 1) / 2), angle, 1.0)
            x = torch.from_numpy(
                np.stack(
                    [
                        cv2.warpAffine(
                            c.numpy(), m, (self.size, self.size), borderMode=cv2.BORDER_REPLICATE
                        )
                        for c in x
                    ]
                )
            )
            rects = (
                (rects.reshape(-1, 2) @ m[:, :2].T + m[:, 2])
                .reshape(rects.shape)
                .astype(np.float32)
            )
        padded = np.full((16, 4, 2), np.nan, np.float32)
        padded[: min(len(rects), 16)] = rects[:16]
        return x, torch.from_numpy(padded)


def naive_fedavg(settings, cornell, partition, raw_root: Path) -> tuple[float, float]:
    """FedAvg as common FL research code writes it. Returns (seconds, final test accuracy %)."""
    from fogl.models import build_model

    ids = [int(row["image_id"]) for row in cornell.index]
    crop, size = (
        Params.load(ROOT / "params.yaml").section("prepare").get("cornell_crop_px", int),
        settings.model.image_size,
    )
    model = build_model(settings.model)
    global_model = copy.deepcopy(model)
    global_model.load_state_dict(initial_state(settings.model, settings.seed))
    loaders = [
        torch.utils.data.DataLoader(
            CornellFiles(
                raw_root, [ids[i] for i in robot["train"]], crop, size, True, settings.seed + k
            ),
            batch_size=settings.train.batch_size,
            shuffle=True,
        )
        for k, robot in enumerate(partition["robots"])
    ]
    test = torch.utils.data.DataLoader(
        CornellFiles(raw_root, [ids[i] for i in partition["test"]], crop, size, False, 0),
        batch_size=32,
    )
    torch.manual_seed(settings.seed)
    t0 = time.perf_counter()
    acc = 0.0
    for rnd in range(settings.rounds):
        states, sizes = [], []
        for loader in loaders:
            local = copy.deepcopy(global_model)  # a fresh copy per client
            local.train()
            opt = make_optimizer(
                local.parameters(),
                settings.train.optimizer,
                settings.train.lr_at(rnd),
                settings.train.momentum,
            )
            for _ in range(settings.train.epochs):
                for x, rects in loader:
                    with forward_precision(
                        settings.train
                    ):  # the cell's arithmetic (train.precision), as ours
                        outputs = local(x)
                    loss = local.loss(outputs.float(), local.targets(rects.numpy()))
                    opt.zero_grad()
                    loss.backward()
                    opt.step()
            states.append(copy.deepcopy(local.state_dict()))
            sizes.append(len(loader.dataset))
        avg = {}
        for key in states[0]:  # a plain Python average
            avg[key] = sum(s[key].float() * n for s, n in zip(states, sizes)) / sum(sizes)
            avg[key] = avg[key].to(states[0][key].dtype)
        global_model.load_state_dict(avg)
        global_model.train()  # evaluation in train mode under no_grad
        flags = []
        with torch.no_grad():
            for x, rects in test:
                flags += list(
                    correct_flags(
                        grasps_to_rectangles(global_model.decode(global_model(x))), rects.numpy()
                    )
                )
        acc = 100.0 * float(np.mean(flags))
    return time.perf_counter() - t0, acc


def ours_fedavg(settings, env) -> tuple[float, float]:
    t0 = time.perf_counter()
    start = initial_state(settings.model, settings.seed)
    res = run_rounds(make_strategy("fedavg"), env, start, Schedule(settings.rounds))
    return time.perf_counter() - t0, res.history[-1].accuracy


# ----------------------------------------------------------------------------- 2. Flower


def flower_fedavg(r: float) -> dict | None:
    """The same FedAvg cell on Flower's simulation engine (benchmarks/flower_cell.py), in a
    subprocess of this environment; None without Flower's Ray extra (``.[simulation]``)."""
    import importlib.util
    import subprocess
    import sys

    if importlib.util.find_spec("ray") is None:
        return None
    python = sys.executable
    out = ROOT / "reports" / "benchmark_flower.json"
    subprocess.run(
        [python, str(ROOT / "benchmarks" / "flower_cell.py"), "--r", str(r), "--out", str(out)],
        cwd=ROOT,
        check=True,
    )
    return json.loads(out.read_text())


# ----------------------------------------------------------------------------- 3. overhead


def bare_loop_throughput(
    settings, env, seconds: float = 8.0, precision: str | None = None
) -> float:
    """Images/s of a bare PyTorch loop: the same model and batch size on preprocessed tensors
    with precomputed targets, no augmentation, one optimiser step per batch, its forward pass in
    ``precision`` (default: the cell's ``train.precision``, the arithmetic ours uses)."""
    from dataclasses import replace

    cfg = replace(settings.train, precision=precision or settings.train.precision)
    data = GraspData.concat([r.train_data for r in env.robots])
    model = env.model
    model.load_state_dict(initial_state(settings.model, settings.seed))
    model.train()
    targets = model.targets(data.rectangles).to(data.inputs.device)
    opt = make_optimizer(model.parameters(), settings.train.optimizer, settings.train.lr)
    b, n, t0, done = settings.train.batch_size, len(data), time.perf_counter(), 0
    while time.perf_counter() - t0 < seconds:
        for i in range(0, n - b + 1, b):
            with forward_precision(cfg):
                outputs = model(data.inputs[i : i + b])
            loss = model.loss(outputs.float(), targets[i : i + b])
            opt.zero_grad()
            loss.backward()
            opt.step()
            done += b
    if data.inputs.is_cuda:
        torch.cuda.synchronize()
    return done / (time.perf_counter() - t0)


def our_throughput(settings, env, cohort: bool) -> float:
    """Images/s of our local training (augmentation and target encoding included) over one
    round of all robots, with or without the stacked cohort."""
    from fogl.federated.cohort import train_robots

    s0 = {k: v.to(env.device) for k, v in initial_state(settings.model, settings.seed).items()}
    images = sum(len(r.train_data) for r in env.robots) * settings.train.epochs
    t0 = time.perf_counter()
    train_robots(env.model, env.robots, s0, 0, 0.0, cohort=cohort)
    if env.device.type == "cuda":
        torch.cuda.synchronize()
    return images / (time.perf_counter() - t0)


# ----------------------------------------------------------------------------- 4. scaling


def robots_iid(env, settings, n: int) -> list[Robot]:
    """``n`` robots dealt evenly from the pool (IID), for the scaling curves."""
    pool = GraspData.concat([r.train_data for r in env.robots] + [r.validation for r in env.robots])
    order = np.random.default_rng(0).permutation(len(pool))
    out = []
    for k, part in enumerate(np.array_split(order, n)):
        split = max(1, len(part) // 10)
        out.append(
            Robot(
                k,
                pool.subset(part[split:]),
                pool.subset(part[:split]),
                settings.train,
                settings.seed,
            )
        )
    return out


def scaling(settings, env, sizes=(10, 20, 40)) -> list[dict]:
    rows = []
    s0 = initial_state(settings.model, settings.seed)
    for n in sizes:
        robots = robots_iid(env, settings, n)
        t0 = time.perf_counter()
        run_rounds(
            make_strategy("fedavg"), replace(env, robots=robots), s0, Schedule(1, evaluate_every=0)
        )
        round_s = time.perf_counter() - t0
        request = EvaluationRequest({f"t{k}": s0 for k in range(n)})
        t0 = time.perf_counter()
        evaluate_on_robots(env.model, robots, request, batched=True)
        cross_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        evaluate_on_robots(env.model, robots, request, batched=False)
        cross_loop_s = time.perf_counter() - t0
        rows.append(
            {
                "robots": n,
                "round_s": round_s,
                "cross_eval_s": cross_s,
                "cross_eval_per_robot_loop_s": cross_loop_s,
                "model_evaluations": n * n,
            }
        )
    return rows


def scaling_plot(rows: list[dict]) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    n = [r["robots"] for r in rows]
    axes[0].plot(n, [r["round_s"] for r in rows], marker="o")
    axes[0].set_xlabel("robots N")
    axes[0].set_ylabel("seconds per FedAvg round")
    axes[1].plot(
        n, [r["cross_eval_s"] for r in rows], marker="o", label="batched (one pass per model)"
    )
    axes[1].plot(
        n, [r["cross_eval_per_robot_loop_s"] for r in rows], marker="s", label="each robot in turn"
    )
    axes[1].set_xlabel("robots N (N^2 model evaluations)")
    axes[1].set_ylabel("seconds per cross-evaluation")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    save_figure(fig, FIG)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--quick", action="store_true", help="2 rounds instead of the default")
    ap.add_argument("--r", type=float, default=1.0)
    args = ap.parse_args()
    rounds = 2 if args.quick else None
    settings, cornell, partition, env = setup(args.r, rounds)
    raw = ROOT / Params.load(ROOT / "params.yaml").section("data").get("cornell_dir", str)
    results = {
        "machine": machine(),
        "rounds": settings.rounds,
        "local_epochs": settings.train.epochs,
        "r": args.r,
    }
    print("1/4 our round loop ...", flush=True)
    results["ours_s"], results["ours_acc"] = ours_fedavg(settings, env)
    print("1/4 the naive loop ...", flush=True)
    results["naive_s"], results["naive_acc"] = naive_fedavg(settings, cornell, partition, raw)
    print("2/4 Flower ...", flush=True)
    results["flower"] = None if args.quick else flower_fedavg(args.r)
    print("3/4 overhead ...", flush=True)
    results["bare_img_s"] = bare_loop_throughput(settings, env)
    results["precision"] = settings.train.precision
    if settings.train.precision != "float32":
        results["bare_float32_img_s"] = bare_loop_throughput(settings, env, precision="float32")
    results["ours_cohort_img_s"] = our_throughput(settings, env, cohort=True)
    results["ours_loop_img_s"] = our_throughput(settings, env, cohort=False)
    print("4/4 scaling ...", flush=True)
    results["scaling"] = scaling(settings, env)
    scaling_plot(results["scaling"])
    write_report(results)
    (ROOT / "reports" / "benchmarks.json").write_text(json.dumps(results, indent=1) + "\n")
    print(
        f"benchmarks: ours {results['ours_s']:.1f}s vs naive {results['naive_s']:.1f}s "
        f"({results['naive_s'] / results['ours_s']:.1f}x); report {OUT}"
    )


def write_report(res: dict) -> None:
    lines = [
        "# Benchmarks",
        "",
        f"Machine: {res['machine']}. Command: `python benchmarks/run.py` "
        "(repository root, after `dvc repro`).",
        f"Cell: FedAvg, r = {res['r']:g}, {res['rounds']} rounds x {res['local_epochs']} "
        "local epochs, 20 robots, default scale.",
        "",
        "## 1. Our round loop versus a naive reference loop",
        "",
        "| engine | wall time (s) | final test accuracy (%) |",
        "|---|---|---|",
        "| ours (in-memory tensors, stacked cohort, inference-mode evaluation) "
        f"| {res['ours_s']:.1f} | {res['ours_acc']:.2f} |",
        "| naive (deepcopy per client, DataLoader decoding the Cornell files, eval in train mode) "
        f"| {res['naive_s']:.1f} | {res['naive_acc']:.2f} |",
        "",
        f"Speed-up: **{res['naive_s'] / res['ours_s']:.1f}x** (goal: at least 3x). The "
        "accuracies differ because the naive loop augments differently (per-sample OpenCV "
        "rotation only) and evaluates with batch statistics.",
        "",
        "## 2. Our engine versus Flower's simulation engine",
        "",
    ]
    if res["flower"] is None:
        lines += [
            "Flower's simulation engine is not installed (`pip install -e '.[simulation]'`, "
            "as `make benchmarks` does); no measurement.",
            "",
        ]
    else:
        f = res["flower"]
        lines += [
            "| engine | wall time (s) | final test accuracy (%) |",
            "|---|---|---|",
            f"| ours | {res['ours_s']:.1f} | {res['ours_acc']:.2f} |",
            f"| Flower {f['flwr']} simulation engine (Ray; our robot code in its ClientApp, "
            f"its FedAvg) | {f['seconds']:.1f} | {f['accuracy']:.2f} |",
            "",
            f"Speed-up: **{f['seconds'] / res['ours_s']:.1f}x** (goal: at least 5x). Flower ran "
            "two ClientApp actors (one CPU and one torch thread each) training robot by robot; "
            "ours ran in one process with one torch thread, all robots in one stacked cohort. "
            "Both run the same convolutions, which take most of a cell (reports/profile.md): a "
            "5x ratio would need Flower's own cost (Ray's start-up, scheduling and "
            "serialisation) to be about four times that compute, and at this model size it is "
            "not.",
            "",
        ]
    over = 1.0 - res["ours_cohort_img_s"] / res["bare_img_s"]
    lines += [
        "## 3. Orchestration overhead",
        "",
        "| loop | training throughput (images/s) |",
        "|---|---|",
        "| bare PyTorch loop (same model, batch size, precomputed targets, no augmentation) "
        f"| {res['bare_img_s']:.0f} |",
        "| ours, stacked cohort (augmentation and targets included) "
        f"| {res['ours_cohort_img_s']:.0f} |",
        f"| ours, robot by robot | {res['ours_loop_img_s']:.0f} |",
        *(
            [
                "| bare loop in float32 (for reference: the rows above use train.precision = "
                f"{res['precision']}) | {res['bare_float32_img_s']:.0f} |"
            ]
            if "bare_float32_img_s" in res
            else []
        ),
        "",
        f"Overhead versus the bare loop: **{100 * over:.0f}%** for the stacked cohort the "
        "pipeline uses (goal: at most 10%; negative = faster than the bare loop), "
        f"{100 * (1.0 - res['ours_loop_img_s'] / res['bare_img_s']):.0f}% robot by robot "
        "(the path AlexNet and ResNet-50 take), which includes augmentation and target "
        "encoding that the bare loop skips.",
        "",
        "## 4. Scaling",
        "",
        "| robots N | s per FedAvg round | cross-evaluation s (batched) "
        "| cross-evaluation s (robot by robot) | model evaluations |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['robots']} | {r['round_s']:.2f} | {r['cross_eval_s']:.2f} "
        f"| {r['cross_eval_per_robot_loop_s']:.2f} | {r['model_evaluations']} |"
        for r in res["scaling"]
    ]
    lines += ["", "![scaling](figures/benchmark_scaling.png)", ""]
    OUT.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
