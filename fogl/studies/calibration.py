"""The calibration study: the synthetic benchmark against published facts about real grasp
detectors, on the *calibration draw* (the benchmark rendered with ``calibration.generate_seed``,
never the tables' ``generate.seed``), so that no image the tables train on or score enters it.

Per seed of ``seeds``, on that seed's IID partition of the calibration draw, one central model
per split (:mod:`fogl.experiments.calibration`), every one trained for the image-wise split's
number of optimiser steps:

* image-wise: the Oracle's split (the robots' training images; the test split and every held-out
  view scored);
* held-out objects: the Cornell objects of every category with two or more objects dealt to
  ``calibration.object_folds`` folds; fold by fold, train on the other objects and score the
  fold's; the score pooled over the folds (every such object scored once, by a model that never
  saw it);
* leave-one-category-out: each robot category in turn never trained on; the mean over them;
* single-category transfer: per fold, each robot of the r = 1 partition trained alone with the
  cells' schedule on its shard without the fold's objects, scored on the fold's objects of every
  category; own category minus the others, pooled over the folds.

A task is ``(kind, seed, *args)``; :func:`seed_figures` turns one seed's task results into its
figures, and a :class:`Target` judges a figure's mean over the seeds. A further target is a task
kind in :data:`TASK_KINDS`, a figure in :func:`seed_figures` and a :class:`Target`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..experiments.calibration import (
    central_run,
    image_wise,
    leave_category_out,
    object_folds,
    object_names,
    object_wise,
    pool_rows,
    round_steps,
    seed_partition,
    single_object_categories,
)
from ..experiments.run import Datasets
from ..experiments.settings import Settings
from ..experiments.transfer import accuracy_matrix, unseen_transfer
from ..io import atomic_file
from ..reporting.intervals import NO_SPREAD, Interval, Within, mean_ci

COMMAND = "dvc repro studies/dvc.yaml:calibration"

# The published figures the benchmark is calibrated on; every other published number (the
# paper's tables included) is held out: a prediction, never a target.
PUBLISHED = (
    "image-wise vs held-out objects 96.0 vs 96.1 % (Chu et al., RA-L 2018)",
    "image-wise vs held-out objects 94.4 vs 91.0 % (Wang et al., 2019)",
    "GR-ConvNet 97.7 % image-wise (Kumra et al., 2020)",
)


@dataclass(frozen=True)
class AtLeast:
    """The target: the figure is at least ``threshold``."""

    threshold: float

    def holds_at(self, x: float) -> bool:
        return x >= self.threshold

    def describe(self) -> str:
        return f">= {self.threshold:g}"


@dataclass(frozen=True)
class Target:
    """A calibration target: a figure (a key of :func:`seed_figures`), the rule its mean must
    meet, and the published figures it stands for."""

    label: str
    figure: str
    rule: AtLeast | Within
    published: str


TARGETS = (
    Target("image-wise accuracy (%)", "image_wise", AtLeast(90.0), "GR-ConvNet 97.7"),
    Target(
        "image-wise minus held-out objects (points)",
        "object_gap",
        Within(4.0),
        "96.0 vs 96.1 and 94.4 vs 91.0, gaps of -0.1 and 3.4",
    ),
)
# figures reported with their interval and no target
MEASURED = (
    ("image-wise minus leave-one-category-out (points)", "category_gap"),
    ("single-category transfer: own category minus the others (points)", "transfer_gap"),
)


def reading(rule: AtLeast | Within, iv: Interval) -> str:
    """How a target reads: met or not by the mean; "met by the mean only" where the interval
    reaches past the threshold; an interval of zero width is "no spread measured", one seed "no
    interval"."""
    if iv.n == 0 or math.isnan(iv.mean):
        return "not measured"
    met = "met" if rule.holds_at(iv.mean) else "not met"
    if math.isnan(iv.half_width):
        return f"{met} (one seed: no interval)"
    if iv.no_spread:
        return f"{met} ({NO_SPREAD})"
    if met == "met" and not (rule.holds_at(iv.low) and rule.holds_at(iv.high)):
        return "met by the mean only"
    return met


def interval_text(iv: Interval) -> str:
    """``mean ± half-width``; a zero-width interval says that no spread was measured."""
    if iv.no_spread:
        return f"{iv.mean:.2f} ({NO_SPREAD})"
    return iv.text()


# ---------------------------------------------------------------- the tasks


@dataclass
class StudyData:
    """What every task reads: the settings, the calibration draw's prepared data, each image's
    Cornell object and the number of object folds (the folds themselves are the seed's)."""

    settings: Settings
    data: Datasets
    n_folds: int
    objects: list[str] = field(init=False)
    heldout_objects: list[str] = field(init=False)
    _folds: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self.objects = object_names(self.data.cornell)
        self.heldout_objects = [] if self.data.heldout is None else object_names(self.data.heldout)

    @property
    def categories(self) -> list[str]:
        return self.data.cornell.categories

    @property
    def heldout_categories(self) -> list[str]:
        return [] if self.data.heldout is None else self.data.heldout.categories

    def partition(self, seed: int) -> dict:
        return seed_partition(self.settings, self.data, seed)

    def folds(self, seed: int) -> dict[str, int]:
        """The seed's ``{object: fold}`` (:func:`object_folds` over its pool)."""
        if seed not in self._folds:
            pool = pool_rows(self.partition(seed))
            folds = object_folds(pool, self.categories, self.objects, self.n_folds, seed)
            if len(folds) < self.n_folds:
                raise ConfigError(
                    f"calibration.object_folds = {self.n_folds} exceeds the {len(folds)} Cornell "
                    "objects of the categories with two or more objects: a fold would be empty"
                )
            self._folds[seed] = folds
        return self._folds[seed]

    def steps(self, seed: int) -> int:
        """Optimiser steps per round of every split: the image-wise split's."""
        n = len(image_wise(self.partition(seed), 0).train)
        return round_steps(n, self.settings.train)

    def run(self, task: tuple) -> dict:
        kind, seed, *args = task
        return TASK_KINDS[kind](self, seed, *args)


def _central(study: StudyData, seed: int, split) -> dict:
    res = central_run(study.settings, study.data, split, seed, study.steps(seed))
    return {
        "correct": res.correct,
        "categories": res.categories,
        "n_train": res.n_train,
        "n_steps": res.n_steps,
    }


def _image(study: StudyData, seed: int) -> dict:
    n_held = 0 if study.data.heldout is None else len(study.data.heldout)
    return _central(study, seed, image_wise(study.partition(seed), n_held))


def _objects(study: StudyData, seed: int, fold: int) -> dict:
    pool = pool_rows(study.partition(seed))
    split = object_wise(pool, study.objects, study.heldout_objects, study.folds(seed), fold)
    return _central(study, seed, split)


def _category(study: StudyData, seed: int, category: str) -> dict:
    pool = pool_rows(study.partition(seed))
    split = leave_category_out(pool, study.categories, study.heldout_categories, category)
    return _central(study, seed, split)


def _transfer(study: StudyData, seed: int, fold: int) -> dict:
    return unseen_transfer(
        study.settings,
        study.data,
        seed,
        study.objects,
        study.heldout_objects,
        study.folds(seed),
        fold,
    )


TASK_KINDS: dict[str, Callable[..., dict]] = {
    "image": _image,
    "objects": _objects,
    "category": _category,
    "transfer": _transfer,
}


def robot_categories(settings: Settings) -> list[str]:
    """The categories the robots hold (the first ``partition.n_robots``)."""
    p = settings.partition
    return list(p.robot_categories[: p.n_robots])


def study_tasks(seeds: Sequence[int], categories: Sequence[str], n_folds: int) -> list[tuple]:
    """Every task of the study."""
    tasks = [("transfer", s, f) for s in seeds for f in range(n_folds)]
    tasks += [("image", s) for s in seeds]
    tasks += [("objects", s, f) for s in seeds for f in range(n_folds)]
    tasks += [("category", s, c) for s in seeds for c in categories]
    return tasks


@dataclass(frozen=True)
class StudyJob:
    """What a pool worker loads: the params file and the calibration draw's prepared folders."""

    params_path: str
    cornell_dir: str
    heldout_dir: str
    n_folds: int

    def load(self) -> StudyData:
        data = Datasets.load(self.cornell_dir, None, self.heldout_dir)
        return StudyData(Settings.load(self.params_path), data, self.n_folds)


_WORKER: dict = {}


def _init(job: StudyJob) -> None:
    import torch

    from ..compute import deterministic_cuda

    study = job.load()
    torch.set_num_threads(study.settings.torch_threads)
    if study.settings.device == "cuda" and study.settings.deterministic:
        deterministic_cuda()
    _WORKER["study"] = study


def _task(task: tuple) -> tuple[tuple, dict]:
    return task, _WORKER["study"].run(task)


def study_results(job: StudyJob, tasks: list[tuple], workers: int) -> dict:
    """``{task: result}`` over a pool of ``workers`` processes."""
    from ..experiments.pool import study_results as pool_results

    return pool_results(_task, tasks, workers, _init, (job,), "calibration")


# ---------------------------------------------------------------- figures and report


def _accuracy(correct: np.ndarray, mask: np.ndarray | None = None) -> float:
    c = np.asarray(correct, dtype=bool)
    if mask is not None:
        c = c[mask]
    return 100.0 * float(c.mean()) if c.size else math.nan


def seed_figures(results: dict, seed: int, categories: Sequence[str], n_folds: int) -> dict:
    """One seed's figures from its task results (the gaps paired within the seed)."""
    image = results[("image", seed)]
    folds = [results[("objects", seed, f)] for f in range(n_folds)]
    object_correct = np.concatenate([np.asarray(r["correct"], bool) for r in folds])
    object_cats = sorted({c for r in folds for c in r["categories"]})
    on_object_cats = np.array([c in object_cats for c in image["categories"]], dtype=bool)
    loco = {c: _accuracy(results[("category", seed, c)]["correct"]) for c in categories}
    transfers = [results[("transfer", seed, f)] for f in range(n_folds)]
    names = transfers[0]["names"]
    matrix = accuracy_matrix(
        np.sum([t["correct"] for t in transfers], axis=0),
        np.sum([t["scored"] for t in transfers], axis=0),
    )
    off = ~np.eye(len(names), dtype=bool)
    steps = {
        "image": image["n_steps"],
        "objects": [r["n_steps"] for r in folds],
        "category": [results[("category", seed, c)]["n_steps"] for c in categories],
    }
    figures = {
        "seed": seed,
        "image_wise": _accuracy(image["correct"]),
        "image_wise_object_categories": _accuracy(image["correct"], on_object_cats),
        "object_wise": _accuracy(object_correct),
        "leave_category_out": float(np.mean(list(loco.values()))),
        "transfer_own": float(np.nanmean(np.diag(matrix))),
        "transfer_other": float(np.nanmean(matrix[off])),
    }
    figures["object_gap"] = figures["image_wise_object_categories"] - figures["object_wise"]
    figures["category_gap"] = figures["image_wise"] - figures["leave_category_out"]
    figures["transfer_gap"] = figures["transfer_own"] - figures["transfer_other"]
    figures.update(
        object_categories=object_cats,
        per_category=loco,
        transfer_names=names,
        transfer_matrix=matrix.tolist(),
        n_steps=steps,
        n_train={
            "image": image["n_train"],
            "objects": [r["n_train"] for r in folds],
            "category": [results[("category", seed, c)]["n_train"] for c in categories],
        },
        n_test={"image": len(image["correct"]), "objects": len(object_correct)},
    )
    return figures


def steps_held_fixed(per_seed: list[dict]) -> bool:
    """Whether every split of every seed took the image-wise split's optimiser steps."""
    for p in per_seed:
        s = p["n_steps"]
        if any(n != s["image"] for n in s["objects"] + s["category"]):
            return False
    return True


def _summary(per_seed: list[dict]) -> dict[str, Interval]:
    keys = [k for k, v in per_seed[0].items() if isinstance(v, float)]
    return {k: mean_ci(p[k] for p in per_seed) for k in keys}


@dataclass(frozen=True)
class ReportPaths:
    markdown: Path
    json: Path
    figure: Path


def write_report(
    per_seed: list[dict],
    paths: ReportPaths,
    draw_seed: int,
    n_folds: int,
    settings: Settings,
    minutes: float,
    machine: str,
    single_object: Sequence[str],
) -> str:
    """reports/calibration.md, its JSON and the mean transfer matrix's figure; returns the
    Markdown."""
    from ..reporting.figures import transfer_heatmap

    seeds = [p["seed"] for p in per_seed]
    ivs = _summary(per_seed)
    first = per_seed[0]
    names = first["transfer_names"]
    train = settings.train
    steps = first["n_steps"]["image"]
    fixed = steps_held_fixed(per_seed)
    lines = [
        "# Calibration of the synthetic benchmark against published facts",
        "",
        f"Command: `{COMMAND}` ({len(seeds)} seeds: {', '.join(map(str, seeds))}; {minutes:.0f} "
        f"min on {machine}).",
        "",
        f"**Benchmark draw.** Every run here is on the calibration draw, the synthetic benchmark "
        f"rendered with generator seed {draw_seed} (`calibration.generate_seed`, "
        "`data/calibration/`). The tables run on the draw of `generate.seed`, which the validate "
        "stage keeps different: no image of the tables, their test images included, is trained "
        "on or scored here.",
        "",
        "**Splits.** Central training on each seed's IID partition of this draw (the robots' "
        "images; the server's `others` set unused), from the seed's start model with the "
        f"Oracle's schedule ({settings.rounds} rounds, the learning rate x {train.lr_decay:g} "
        "every round, one optimiser), scored once at the end:",
        "",
        "* image-wise: the Oracle's split, the robots' training images; scored on the test split "
        f"and every held-out view ({first['n_test']['image']} images, seed {seeds[0]});",
        f"* held-out objects: the Cornell objects of every category with two or more objects "
        f"dealt to {n_folds} folds (seeded, each object in one fold); per fold, trained on the "
        "other objects' images and scored on the fold's images and held-out views; pooled over "
        f"the folds ({first['n_test']['objects']} images, seed {seeds[0]}). "
        f"{_single_object_text(single_object)} The gap compares the image-wise model on the "
        "same categories;",
        "* leave-one-category-out: each robot category in turn left out of training and scored "
        "alone; the mean over the categories;",
        f"* single-category transfer: per fold, each robot of the r = 1 partition trained alone "
        f"as the cells' robots train ({settings.rounds} rounds of {_epochs(train.epochs)}, "
        "the learning rate decayed every round) on its shard without the fold's objects, and "
        "scored on the fold's objects of every category, its own included: every image scored "
        "is of an object the model never trained on. Pooled over the folds; categories with a "
        "single object have no unseen object of their own and are left out.",
        "",
        f"**Steps held fixed.** Every central model takes the image-wise split's number of "
        f"optimiser steps ({steps} for seed {seeds[0]}: {settings.rounds} rounds x "
        f"{_epochs(train.epochs)} over its {first['n_train']['image']} images at batch "
        f"{train.batch_size}), whatever its training set's size: each round runs as many whole "
        "epochs as fit and the rest of its steps on a random subset"
        + (". Checked: every split of every seed took them." if fixed else ".")
        + ("" if fixed else " **Not every split took them** (see the JSON's `n_steps`)."),
        "",
        "**Published figures used** (real detectors on Cornell): "
        + "; ".join(PUBLISHED)
        + ". No other published figure is used; every number of the paper's tables is held "
        "out.",
        "",
        "Each figure: the mean over the seeds ± the half-width of its 95% interval (Student t "
        "over the seeds), a gap paired within a seed. A target is met or not by the mean; one "
        "whose interval reaches past its threshold reads *met by the mean only*.",
        "",
        "| target | figure | ours | reading |",
        "|---|---|---|---|",
    ]
    targets = []
    for t in TARGETS:
        iv = ivs[t.figure]
        verdict = reading(t.rule, iv)
        targets.append(
            {
                "label": t.label,
                "figure": t.figure,
                "rule": t.rule.describe(),
                "published": t.published,
                "mean": iv.mean,
                "half_width": iv.half_width,
                "n": iv.n,
                "reading": verdict,
            }
        )
        lines.append(
            f"| {t.label} {t.rule.describe()} (published: {t.published}) | `{t.figure}` | "
            f"{interval_text(iv)} | {verdict} |"
        )
    lines += [
        "",
        "Measured, with no target:",
        "",
        "| figure | key | ours |",
        "|---|---|---|",
    ]
    for label, key in MEASURED:
        lines.append(f"| {label} | `{key}` | {interval_text(ivs[key])} |")
    lines += [
        "",
        f"Image-wise accuracy: {interval_text(ivs['image_wise'])} on every category, "
        f"{interval_text(ivs['image_wise_object_categories'])} on the held-out-object split's "
        f"categories; held-out objects: {interval_text(ivs['object_wise'])}; "
        f"leave-one-category-out (mean over {len(first['per_category'])} categories): "
        f"{interval_text(ivs['leave_category_out'])}.",
        "",
        f"Single-category transfer on unseen objects ({len(names)} categories): "
        f"{interval_text(ivs['transfer_own'])} on its own category, "
        f"{interval_text(ivs['transfer_other'])} on the others.",
        "",
        "![mean transfer matrix on unseen objects](figures/calibration_transfer.png)",
        "",
        "Leave-one-category-out per category (mean over the seeds):",
        "",
        "| category | accuracy (%) |",
        "|---|---|",
    ]
    for c in first["per_category"]:
        lines.append(f"| {c} | {interval_text(mean_ci(p['per_category'][c] for p in per_seed))} |")
    met = sum(t["reading"].startswith("met") for t in targets)
    lines += [
        "",
        f"calibration (draw {draw_seed}): {met} of {len(targets)} targets met by the mean; "
        + "; ".join(
            f"{t['figure']} {interval_text(ivs[t['figure']])} {t['reading']}" for t in targets
        ),
    ]
    text = "\n".join(lines) + "\n"
    matrix = np.nanmean([p["transfer_matrix"] for p in per_seed], axis=0)
    record = {
        "command": COMMAND,
        "generate_seed": draw_seed,
        "seeds": seeds,
        "object_folds": n_folds,
        "single_object_categories": list(single_object),
        "steps_held_fixed": fixed,
        "summary": {
            k: {"mean": v.mean, "half_width": v.half_width, "n": v.n} for k, v in ivs.items()
        },
        "targets": targets,
        "transfer": {"names": names, "mean_matrix": matrix.tolist()},
        "per_seed": per_seed,
    }
    paths.markdown.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(paths.markdown) as f:
        f.write(text)
    with atomic_file(paths.json) as f:
        f.write(json.dumps(_finite(record), indent=1) + "\n")
    transfer_heatmap(
        matrix, names, paths.figure, f"Lone category models on unseen objects, seeds {seeds}"
    )
    return text


def _epochs(n: int) -> str:
    return f"{n} local epoch" + ("" if n == 1 else "s")


def _single_object_text(categories: Sequence[str]) -> str:
    xs = list(categories)
    if not xs:
        return "Every category has two or more objects."
    names = ", ".join(xs[:-1]) + (" and " if len(xs) > 1 else "") + xs[-1]
    verb = "has" if len(xs) == 1 else "have"
    return (
        f"{names} {verb} a single object, so {'it stays' if len(xs) == 1 else 'they stay'} out "
        "of this split (holding it out is leave-one-category-out) and always in training."
    )


def _finite(obj):
    """``obj`` with NaN and infinities as None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def run_study(
    study_or_job: StudyData | StudyJob,
    seeds: Sequence[int],
    workers: int,
) -> tuple[list[dict], list[str]]:
    """Every task over ``seeds`` (in this process for a :class:`StudyData`, on a pool of
    ``workers`` for a :class:`StudyJob`); returns the per-seed figures and the categories with
    a single object."""
    study = study_or_job if isinstance(study_or_job, StudyData) else study_or_job.load()
    categories = robot_categories(study.settings)
    tasks = study_tasks(seeds, categories, study.n_folds)
    if isinstance(study_or_job, StudyData):
        results = {task: study.run(task) for task in tasks}
    else:
        results = study_results(study_or_job, tasks, workers)
    per_seed = [seed_figures(results, s, categories, study.n_folds) for s in seeds]
    pool = pool_rows(study.partition(seeds[0]))
    return per_seed, single_object_categories(pool, study.categories, study.objects)
