"""Calibration report of the synthetic benchmark against published facts about real grasp
detectors, written to reports/calibration.md (+ .json, and the mean transfer matrix as a figure).

    python tools/calibration.py            # every seed of params.yaml, both cores
    python tools/calibration.py --seeds 0  # one seed

Central training at the Oracle budget and the default scale (fogl.experiments.calibration), per
seed: image-wise accuracy (the Oracle's split: new views of the training objects), object-wise
(about 20% of each category's object instances held out, every category still in training) and
leave-one-category-out (each robot category in turn, never seen in training; the mean over the
categories), and the single-category transfer matrix (a lone robot at r = 1.0 per row). The
targets, from real detectors on Cornell: image-wise >= 90%, object-wise within 4 points of it,
leave-one-category-out within 10. The gaps are paired within a seed. Only these central runs are
calibrated on; no federated result enters.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from fogl.config import GenerateConfig, Params
from fogl.data.synthetic import default_cornell_plan, plan_heldout
from fogl.experiments import CellSpec, Datasets, build_run
from fogl.experiments.calibration import (
    central_accuracy,
    image_wise,
    leave_category_out,
    object_wise,
    pool_rows,
    seed_partition,
)
from fogl.experiments.pool import study_results
from fogl.experiments.settings import Settings
from fogl.experiments.transfer import transfer_matrix
from fogl.reporting.figures import transfer_heatmap
from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine

ROOT = Path(__file__).resolve().parents[1]
PREPARED = ROOT / "data" / "prepared"
OUT = ROOT / "reports" / "calibration"
FIG = ROOT / "reports" / "figures" / "calibration_transfer.png"
OBJECT_FRACTION = 0.2
TARGETS = {"image_wise": 90.0, "object_gap": 4.0, "category_gap": 10.0}

_W: dict = {}


def _init(params_path: str) -> None:
    import torch

    torch.set_num_threads(1)
    p = Params.load(params_path)
    gen = GenerateConfig.from_params(p)
    data = Datasets.load(PREPARED / "cornell", None, PREPARED / "cornell-heldout")
    # the object instance of every image, from the generator's plan (image id -> instance)
    plan = default_cornell_plan(gen.seed, gen.cornell_views_per_object)
    main = {x.image_id: x.object_id for x in plan}
    held = {x.image_id: x.object_id for x in plan_heldout(plan, gen.heldout_views_per_object)}
    heldout_index = [] if data.heldout is None else data.heldout.index
    _W.update(
        settings=Settings.from_params(p),
        data=data,
        instances=np.array([main[int(r["image_id"])] for r in data.cornell.index]),
        heldout_instances=np.array([held[int(r["image_id"])] for r in heldout_index], dtype=int),
    )


def _task(task: tuple) -> tuple[tuple, object]:
    kind, seed, *rest = task
    settings, data = _W["settings"], _W["data"]
    partition = seed_partition(settings, data, seed)
    cats, held_cats = data.cornell.categories, (data.heldout.categories if data.heldout else [])
    n_held = 0 if data.heldout is None else len(data.heldout)
    if kind == "transfer":
        run = build_run(CellSpec("fedavg", 1.0, seed=seed), settings, data)
        n_split = len(run.env.test) - n_held  # the test split first, then the held-out views
        test_cats = [cats[int(i)] for i in run.env.test.rows[:n_split]] + held_cats
        epochs = run.settings.rounds * run.settings.train.epochs
        matrix, names = transfer_matrix(
            run.env.model, run.env.robots, run.start, run.env.test, test_cats, epochs
        )
        return task, {"matrix": matrix.tolist(), "names": names}
    pool = pool_rows(partition)
    if kind == "image":
        split = image_wise(partition, n_held)
    elif kind == "object":
        split = object_wise(
            pool, cats, _W["instances"], _W["heldout_instances"], OBJECT_FRACTION, seed
        )
    else:
        split = leave_category_out(pool, cats, held_cats, rest[0])
    return task, {
        "accuracy": central_accuracy(settings, data, split, seed),
        "n_train": len(split.train),
        "n_test": len(split.test) + len(split.heldout),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", help="default: params.yaml's seeds")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    settings = Settings.load(ROOT / "params.yaml")
    seeds = tuple(args.seeds or settings.seeds)
    categories = list(settings.partition.robot_categories)
    tasks = [(k, s) for s in seeds for k in ("image", "object", "transfer")]
    tasks += [("category", s, c) for s in seeds for c in categories]
    t0 = time.perf_counter()
    results = study_results(
        _task, tasks, args.workers, _init, (str(ROOT / "params.yaml"),), "calibration"
    )
    minutes = (time.perf_counter() - t0) / 60
    per_seed = []
    for s in seeds:
        image = results[("image", s)]["accuracy"]
        obj = results[("object", s)]["accuracy"]
        loco = {c: results[("category", s, c)]["accuracy"] for c in categories}
        loco_mean = float(np.mean(list(loco.values())))
        matrix = np.array(results[("transfer", s)]["matrix"])
        per_seed.append(
            {
                "seed": s,
                "image_wise": image,
                "object_wise": obj,
                "leave_category_out": loco_mean,
                "object_gap": image - obj,
                "category_gap": image - loco_mean,
                "per_category": loco,
                "transfer_own": float(np.nanmean(np.diag(matrix))),
                "transfer_other": float(np.nanmean(matrix[~np.eye(len(matrix), dtype=bool)])),
                "n_test": {k: results[(k, s)]["n_test"] for k in ("image", "object")},
            }
        )
    names = results[("transfer", seeds[0])]["names"]
    mean_matrix = np.mean([results[("transfer", s)]["matrix"] for s in seeds], axis=0)
    command = "python tools/calibration.py" + (
        f" --seeds {' '.join(map(str, seeds))}" if args.seeds else ""
    )
    report = write_report(per_seed, names, mean_matrix, seeds, command, minutes)
    print(report.splitlines()[-1])


def write_report(per_seed, names, matrix, seeds, command, minutes) -> str:
    OUT.parent.mkdir(parents=True, exist_ok=True)
    ivs = {
        k: mean_ci(p[k] for p in per_seed) for k in per_seed[0] if isinstance(per_seed[0][k], float)
    }
    checks = [
        (
            "image-wise accuracy",
            "image_wise",
            f">= {TARGETS['image_wise']:g}",
            ivs["image_wise"].mean >= TARGETS["image_wise"],
        ),
        (
            "image-wise minus object-wise",
            "object_gap",
            f"<= {TARGETS['object_gap']:g}",
            ivs["object_gap"].mean <= TARGETS["object_gap"],
        ),
        (
            "image-wise minus leave-one-category-out",
            "category_gap",
            f"<= {TARGETS['category_gap']:g}",
            ivs["category_gap"].mean <= TARGETS["category_gap"],
        ),
    ]
    n_test = per_seed[0]["n_test"]
    lines = [
        "# Calibration of the synthetic benchmark against published facts",
        "",
        f"Command: `{command}` ({len(seeds)} seeds: {', '.join(map(str, seeds))}; "
        f"{minutes:.0f} min on {machine()}). Central training at the Oracle budget and the "
        "default scale; each figure is the mean over the seeds ± the half-width of its 95% "
        "interval, the gaps paired within a seed."
        f" Test images per run: image-wise {n_test['image']}, object-wise "
        f"{n_test['object']} (seed {seeds[0]}).",
        "",
        "Published facts (real detectors on Cornell): image-wise vs object-wise 96.0 vs 96.1% (Chu "
        "et al., RA-L 2018) and 94.4 vs 91.0% (Wang et al., 2019); GR-ConvNet 97.7% image-wise.",
        "",
        "| target | figure | ours | met (by the mean) |",
        "|---|---|---|---|",
    ]
    for label, key, target, met in checks:
        lines.append(
            f"| {label} {target} | `{key}` | {ivs[key].text()} | {'yes' if met else 'no'} |"
        )
    lines += [
        "",
        f"Object-wise accuracy: {ivs['object_wise'].text()}; leave-one-category-out (mean over "
        f"{len(names)} categories): {ivs['leave_category_out'].text()}.",
        "",
        f"Single-category transfer (a robot holding one category, trained alone for the cells' "
        f"budget): {ivs['transfer_own'].text()} on its own category, "
        f"{ivs['transfer_other'].text()} on the others.",
        "",
        "![mean transfer matrix](figures/calibration_transfer.png)",
        "",
        "Leave-one-category-out per category (mean over the seeds):",
        "",
        "| category | accuracy (%) |",
        "|---|---|",
    ]
    for c in names:
        lines.append(f"| {c} | {mean_ci(p['per_category'][c] for p in per_seed).text()} |")
    met = sum(m for *_, m in checks)
    lines += [
        "",
        f"calibration: {met} of 3 targets met by the mean; image-wise {ivs['image_wise'].text()}, "
        f"object gap {ivs['object_gap'].text()}, category gap {ivs['category_gap'].text()}",
    ]
    text = "\n".join(lines) + "\n"
    OUT.with_suffix(".md").write_text(text)
    OUT.with_suffix(".json").write_text(
        json.dumps({"command": command, "per_seed": per_seed}, indent=1) + "\n"
    )
    transfer_heatmap(matrix, names, FIG, f"Lone category models, mean over seeds {list(seeds)}")
    return text


if __name__ == "__main__":
    sys.exit(main())
