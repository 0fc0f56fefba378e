"""How far the table cells run from this machine's limit, and what each speed lever gains,
written to reports/roofline.md and reports/roofline.json (with the machine and the command).
Run from the repository root after `dvc repro` has prepared the data:

    python benchmarks/roofline.py            # everything (about 15 min on 2 cores)
    python benchmarks/roofline.py --quick    # fewer repetitions, no whole cells (a smoke run)

1. Ceilings: single-thread float32 matmul (the dense-compute peak), and every convolution of the
   stacked cohort alone at the shapes the cohort runs them (20 robots x batch 4), forward and
   backward: the attainable rate for these shapes.
2. Achieved: the stacked cohort's training step, a bare PyTorch loop of one GR-ConvNet, and
   whole table cells, each as counted FLOP / wall time.
3. Levers, each against the same baseline step in this one run: channels-first memory format,
   torch.compile (inductor; BatchNorm / ReLU fused), bfloat16 autocast, a stack twice as large
   (two cells packed), two torch threads in one process against two processes, and evaluating
   the test set only at the last round.

FLOP are counted with torch's FlopCounterMode (multiply and add = 2 FLOP), whose formula for a
grouped convolution's backward pass ignores the groups; it is replaced by the forward count
times the number of gradients computed (input and / or weight), which is exact for any groups.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from dataclasses import replace
from pathlib import Path

import torch
import torch.nn.functional as F
from torch.utils.flop_counter import FlopCounterMode, conv_flop_count

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fogl.experiments import CellSpec, Datasets, build_run  # noqa: E402
from fogl.experiments.settings import Settings  # noqa: E402
from fogl.models import grconvnet  # noqa: E402
from fogl.models.grconvnet import GRConvNet  # noqa: E402
from fogl.reporting.measurement import machine  # noqa: E402

OUT_MD = ROOT / "reports" / "roofline.md"
OUT_JSON = ROOT / "reports" / "roofline.json"
ROBOTS, BATCH = 20, 4  # the cohort's stack at the default scale: (BATCH, 4 * ROBOTS, S, S)
CELLS = (
    CellSpec("fedavg", 1.0),
    CellSpec("fedavg", 1.0, variant="fogl"),
    CellSpec("feddf", 1.0, variant="fogl-l", scenario="cornell"),
    CellSpec("ensemble", 1.0),
    CellSpec("fedavg", 1.0, scenario="cornell", backbone="resnet50"),
)


def _conv_backward_flop(grad_out_shape, x_shape, w_shape, *args, **kwargs) -> int:
    # args: bias, stride, padding, dilation, transposed, output_padding, groups, output_mask
    transposed, output_mask = args[4], args[7]
    forward = conv_flop_count(x_shape, w_shape, grad_out_shape, transposed=transposed)
    return forward * (int(output_mask[0]) + int(output_mask[1]))


def flop_counter() -> FlopCounterMode:
    aten = torch.ops.aten
    return FlopCounterMode(
        display=False, custom_mapping={aten.convolution_backward: _conv_backward_flop}
    )


def seconds_per_call(fn, reps: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps


def counted(fn) -> int:
    with flop_counter() as counter:
        fn()
    return counter.get_total_flops()


def matmul_peak(reps: int, n: int = 1024) -> float:
    a, b = torch.randn(n, n), torch.randn(n, n)
    return 2 * n**3 / seconds_per_call(lambda: a @ b, reps) / 1e9


class _ChannelsFirst:
    """Stands in for ``torch`` inside grconvnet.py so that its forward keeps NCHW."""

    channels_last = torch.contiguous_format

    def __getattr__(self, name):
        return getattr(torch, name)


def stacked_step(m: int, size: int, channels: int, channels_last: bool = True, bf16=False):
    """One training step of an m-robot stack (forward, smooth-L1 loss, gradients), as
    fogl.federated.cohort runs it, and its inputs."""
    net = GRConvNet(size, channels, groups=m).train()
    if channels_last:
        net = net.to(memory_format=torch.channels_last)
    x = torch.randn(BATCH, 4 * m, size, size)  # (batch, 4 * robots, S, S)
    y = torch.randn(BATCH, 4 * m, size, size)
    params = list(net.parameters())

    def step(model=net):
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            out = model(x).float()
        for p in params:
            p.grad = None
        F.smooth_l1_loss(out, y).backward()

    if channels_last:
        return step

    def step_cf():
        saved, grconvnet.torch = grconvnet.torch, _ChannelsFirst()
        try:
            return step()
        finally:
            grconvnet.torch = saved

    return step_cf


def conv_layers(m: int, size: int, channels: int, reps: int) -> list[dict]:
    """Every convolution of the stack alone, forward + backward, at the cohort's shapes."""
    net = GRConvNet(size, channels, groups=m).to(memory_format=torch.channels_last).train()
    inputs = {}
    convs = {
        name: mod
        for name, mod in net.named_modules()
        if isinstance(mod, torch.nn.Conv2d | torch.nn.ConvTranspose2d)
    }

    def keep_input(mod, args, output, name):
        inputs.setdefault(name, args[0])  # returns None: the output stays as it is

    hooks = [
        mod.register_forward_hook(lambda mod, a, o, name=name: keep_input(mod, a, o, name))
        for name, mod in convs.items()
    ]
    net(torch.randn(BATCH, 4 * m, size, size))
    for h in hooks:
        h.remove()
    rows = []
    for name, mod in convs.items():
        x = inputs[name].detach().clone().requires_grad_(name != "conv1")  # no grad for the data
        wrt = [mod.weight, mod.bias] + ([x] if x.requires_grad else [])
        grad_out = torch.randn_like(mod(x))

        def fwd_bwd(mod=mod, x=x, wrt=wrt, grad_out=grad_out):
            for t in wrt:
                t.grad = None
            mod(x).backward(grad_out)

        flop = counted(fwd_bwd)
        rows.append({"layer": name, "flop": flop, "s": seconds_per_call(fwd_bwd, reps)})
    return rows


def bare_loop(size: int, channels: int, reps: int) -> tuple[int, float]:
    """A plain PyTorch loop over one GR-ConvNet at batch 4 with Adam: (FLOP, s) per step."""
    net = GRConvNet(size, channels).train()
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    x, y = torch.randn(BATCH, 4, size, size), torch.randn(BATCH, 4, size, size)

    def step():
        opt.zero_grad()
        net.loss(net(x), y).backward()
        opt.step()

    return counted(step), seconds_per_call(step, reps)


def _throughput(args) -> float:
    """Steps per second of the baseline stacked step in this process with ``threads``."""
    threads, reps, size, channels = args
    torch.set_num_threads(threads)
    return 1.0 / seconds_per_call(stacked_step(ROBOTS, size, channels), reps)


def levers(size: int, channels: int, reps: int) -> dict:
    base_step = stacked_step(ROBOTS, size, channels)
    base = seconds_per_call(base_step, reps)
    out = {"baseline_s": base}
    out["channels_first_s"] = seconds_per_call(stacked_step(ROBOTS, size, channels, False), reps)
    out["bfloat16_s"] = seconds_per_call(stacked_step(ROBOTS, size, channels, bf16=True), reps)
    out["stack_2x_per_robot_s"] = (
        seconds_per_call(stacked_step(2 * ROBOTS, size, channels), reps) / 2
    )
    t0 = time.perf_counter()
    try:
        net = GRConvNet(size, channels, groups=ROBOTS).to(memory_format=torch.channels_last)
        compiled = torch.compile(net.train())
        params = list(compiled.parameters())
        x = torch.randn(BATCH, 4 * ROBOTS, size, size)
        y = torch.randn(BATCH, 4 * ROBOTS, size, size)

        def compiled_step():
            for p in params:
                p.grad = None
            F.smooth_l1_loss(compiled(x), y).backward()

        compiled_step()
        out["compile_first_call_s"] = time.perf_counter() - t0
        out["compile_s"] = seconds_per_call(compiled_step, reps)
    except Exception as err:  # inductor needs a C++ compiler; report rather than fail
        out["compile_error"] = f"{type(err).__name__}: {err}"[:300]
    torch.set_num_threads(2)
    out["two_threads_one_process_steps_per_s"] = _throughput((2, reps, size, channels))
    torch.set_num_threads(1)
    with mp.get_context("spawn").Pool(2) as pool:
        rates = pool.map(_throughput, [(1, reps, size, channels)] * 2)
    out["two_processes_steps_per_s"] = sum(rates)
    out["one_process_steps_per_s"] = 1.0 / base
    return out


def cell_rates(settings: Settings, data: Datasets, quick: bool) -> list[dict]:
    """Whole cells: counted FLOP (one run under the counter) and wall time (one run without)."""
    rows = []
    for spec in CELLS[:1] if quick else CELLS:
        flop = counted(lambda spec=spec: build_run(spec, settings, data).execute())
        t0 = time.perf_counter()
        build_run(spec, settings, data).execute()
        wall = time.perf_counter() - t0
        row = {"cell": spec.label, "flop": flop, "s": wall}
        if spec.backbone == "grconvnet" and not quick:
            last_only = replace(settings, evaluate_every=settings.rounds)
            t0 = time.perf_counter()
            build_run(spec, last_only, data).execute()
            row["evaluate_last_only_s"] = time.perf_counter() - t0
        rows.append(row)
        print(f"roofline: {spec.label} {flop / 1e12:.3f} TFLOP in {wall:.1f} s", flush=True)
    return rows


def seed_compute() -> dict | None:
    """Seconds one seed's cells of the last `dvc repro` took (results/timing/<table>.json, or
    the cells.json of a run that kept them there), summed per backbone family (GR-ConvNet, the
    regressors); None if absent."""
    seconds = {}
    for f in sorted((ROOT / "results" / "cells").glob("*/cells.json")):
        seconds |= {
            c["cell"]: c["seconds"] for c in json.loads(f.read_text())["cells"] if "seconds" in c
        }
    for f in sorted((ROOT / "results" / "timing").glob("*.json")):
        seconds |= json.loads(f.read_text())
    if not seconds:
        return None
    # a run over several seeds keys its cells "<cell>|seed=<s>": one seed is the mean over them
    n_seeds = len({cell.partition("|seed=")[2] for cell in seconds})
    out = {"grconvnet": 0.0, "regressors": 0.0}
    for cell, s in seconds.items():
        out["grconvnet" if "|grconvnet|" in cell else "regressors"] += s / n_seeds
    return out


def gf(flop: float, seconds: float) -> float:
    return flop / seconds / 1e9


def seed_lines(seconds: dict, cells: list[dict], ceiling: float) -> list[str]:
    """One seed's FLOP, estimated as its cells' compute seconds times the achieved rate of the
    measured cells of the same backbone family (their range), against the ceiling."""
    rates = {
        fam: [
            gf(c["flop"], c["s"])
            for c in cells
            if ("|grconvnet|" in c["cell"]) == (fam == "grconvnet")
        ]
        for fam in seconds
    }
    lo = sum(seconds[f] * min(rates[f]) * 1e9 for f in seconds if rates[f])
    hi = sum(seconds[f] * max(rates[f]) * 1e9 for f in seconds if rates[f])
    budget = 20 * 60 * 2 * ceiling * 1e9  # FLOP that 20 min on both cores hold at the ceiling
    return [
        "",
        "## One seed",
        "",
        f"The cells of the last `dvc repro` (their wall times in results/) took "
        f"{seconds['grconvnet']:.0f} s (GR-ConvNet) + {seconds['regressors']:.0f} s (AlexNet, "
        f"ResNet-50) of compute. At the achieved rates of the measured cells of the same family "
        f"above, that is {lo / 1e12:.0f}-{hi / 1e12:.0f} TFLOP. At the convolution ceiling on "
        f"both cores it would take at least {lo / (2 * ceiling * 1e9) / 60:.0f}-"
        f"{hi / (2 * ceiling * 1e9) / 60:.0f} min; 20 min on both cores hold at most "
        f"{budget / 1e12:.0f} TFLOP at that ceiling, {lo / budget:.1f}-{hi / budget:.1f}x less.",
    ]


def report(r: dict, command: str) -> str:
    peak, layers = r["matmul_gflops"], r["layers"]
    conv_flop = sum(x["flop"] for x in layers)
    ceiling = gf(conv_flop, sum(x["s"] for x in layers))
    lines = [
        "# Distance to the hardware's limit",
        "",
        f"Machine: {r['machine']}. Command: `{command}`.",
        "",
        "## Ceilings (one thread, float32)",
        "",
        "| ceiling | GFLOP/s |",
        "|---|---|",
        f"| dense matmul, 1024 x 1024 | {peak:.1f} |",
        f"| the stacked cohort's convolutions alone, forward + backward, at the cohort's shapes "
        f"({ROBOTS} robots x batch {BATCH}) | {ceiling:.1f} |",
        "",
        "| layer | GFLOP per step | ms | GFLOP/s |",
        "|---|---|---|---|",
    ]
    lines += [
        f"| {x['layer']} | {x['flop'] / 1e9:.3f} | {x['s'] * 1e3:.2f} "
        f"| {gf(x['flop'], x['s']):.1f} |"
        for x in layers
    ]
    step = r["stacked_step"]
    rows = [
        (
            f"stacked cohort step ({ROBOTS} robots x batch {BATCH}: forward, loss, gradients)",
            step["flop"],
            step["s"],
        ),
        ("bare PyTorch loop: one GR-ConvNet, batch 4, Adam (per step)", *r["bare_loop"]),
    ] + [(f"cell `{c['cell'].replace('|', ' ')}`", c["flop"], c["s"]) for c in r["cells"]]
    lines += [
        "",
        "## Achieved",
        "",
        "| workload | GFLOP | s | GFLOP/s | of the convolution ceiling | of the matmul peak |",
        "|---|---|---|---|---|---|",
    ]
    for name, flop, s in rows:
        a = gf(flop, s)
        lines.append(
            f"| {name} | {flop / 1e9:.2f} | {s:.3f} | {a:.1f} | {a / ceiling:.2f} "
            f"| {a / peak:.2f} |"
        )
    lv = r["levers"]
    base = lv["baseline_s"]
    lever_rows = [
        ("channels-first instead of channels-last", lv["channels_first_s"], "no"),
        ("bfloat16 autocast (forward)", lv["bfloat16_s"], "yes"),
        (
            f"a stack of {2 * ROBOTS} robots (two cells packed), per {ROBOTS} robots",
            lv["stack_2x_per_robot_s"],
            "no",
        ),
    ]
    if "compile_s" in lv:
        lever_rows.append(
            (
                f"torch.compile (inductor; first call {lv['compile_first_call_s']:.0f} s)",
                lv["compile_s"],
                "yes (fused kernels round differently)",
            )
        )
    lines += [
        "",
        "## Levers on the stacked step (each alone, against the same baseline, this run)",
        "",
        f"Baseline: {base * 1e3:.1f} ms per step (float32, channels-last, eager).",
        "",
        "| lever | ms per step | speed-up | changes the arithmetic |",
        "|---|---|---|---|",
    ]
    lines += [f"| {n} | {s * 1e3:.1f} | {base / s:.2f}x | {c} |" for n, s, c in lever_rows]
    if "compile_error" in lv:
        lines.append(f"| torch.compile | failed: {lv['compile_error']} | | |")
    lines += [
        "",
        "| two cores | steps per second |",
        "|---|---|",
        f"| one process, one thread | {lv['one_process_steps_per_s']:.2f} |",
        f"| one process, two threads | {lv['two_threads_one_process_steps_per_s']:.2f} |",
        f"| two processes, one thread each (as the sweep runs) | "
        f"{lv['two_processes_steps_per_s']:.2f} |",
    ]
    last = [c for c in r["cells"] if "evaluate_last_only_s" in c]
    if last:
        lines += [
            "",
            "| cell | every round s | last round only s | speed-up |",
            "|---|---|---|---|",
        ]
        lines += [
            f"| `{c['cell'].replace('|', ' ')}` | {c['s']:.1f} | {c['evaluate_last_only_s']:.1f} "
            f"| {c['s'] / c['evaluate_last_only_s']:.2f}x |"
            for c in last
        ]
    if r["seed_compute_s"] and r["cells"]:
        lines += seed_lines(r["seed_compute_s"], r["cells"], ceiling)
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, one cell")
    ap.add_argument(
        "--report-only",
        action="store_true",
        help="rewrite the report from reports/roofline.json and results/cells (no measuring)",
    )
    args = ap.parse_args()
    if args.report_only:
        r = json.loads(OUT_JSON.read_text())
        r["seed_compute_s"] = seed_compute()
        OUT_JSON.write_text(json.dumps(r, indent=1) + "\n")
        OUT_MD.write_text(report(r, r["command"]))
        return
    reps = 3 if args.quick else 20
    settings = Settings.load(ROOT / "params.yaml", budget="sweep")
    torch.set_num_threads(settings.torch_threads)
    size, channels = settings.model.image_size, settings.model.channel_size
    step = stacked_step(ROBOTS, size, channels)
    r = {
        "machine": machine(),
        "matmul_gflops": matmul_peak(reps),
        "layers": conv_layers(ROBOTS, size, channels, reps),
        "stacked_step": {"flop": counted(step), "s": seconds_per_call(step, reps)},
        "bare_loop": bare_loop(size, channels, reps * 5),
        "levers": levers(size, channels, reps),
    }
    print("roofline: ceilings, steps and levers measured", flush=True)
    data = Datasets.load(
        ROOT / "data/prepared/sweep/cornell", ROOT / "data/prepared/sweep/jacquard"
    )
    r["cells"] = cell_rates(settings, data, args.quick)
    r["seed_compute_s"] = seed_compute()
    command = "python benchmarks/roofline.py" + (" --quick" if args.quick else "")
    r["command"] = command
    OUT_JSON.write_text(json.dumps(r, indent=1) + "\n")
    OUT_MD.write_text(report(r, command))
    print(f"roofline: report {OUT_MD}")


if __name__ == "__main__":
    main()
