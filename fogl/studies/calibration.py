"""The calibration study: the synthetic benchmark against published facts about real grasp
detectors, on the *calibration draw* (the benchmark rendered with ``calibration.generate_seed``,
never the tables' ``generate.seed``), so that no image the tables train on or score enters it.

Per seed of ``seeds``, on that seed's IID partition of the calibration draw, one central model
per split (:mod:`fogl.experiments.central`), every one trained for the image-wise split's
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

and, per seed, the federated cells whose published values describe the environment (Table II's
Oracle, FedAvg and local-Ensemble rows): FedAvg at every non-IID ratio r of Table II, the local
Ensemble at r = 1.0 and the A/A replicas (FedAvg at IID and r = 1.0 with only the robots' training
stream redrawn). From the A/A spread, the smallest paired effect a number of seeds can settle
(per claim and under Holm's strictest step over the claims' family).

A task is ``(kind, seed, *args)``; :func:`seed_figures` turns one seed's task results into its
figures, and a :class:`Target` judges a figure's mean over the seeds. A further target is a task
kind in :data:`TASK_KINDS`, a figure in :func:`seed_figures` and a :class:`Target`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..config import CalibrationConfig, Params, calibration_budget
from ..errors import ConfigError
from ..experiments.cache import CellCache
from ..experiments.central import (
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
from ..experiments.paper import AA_CELLS
from ..experiments.run import Datasets
from ..experiments.settings import Settings
from ..experiments.spec import CellSpec
from ..experiments.transfer import accuracy_matrix, unseen_transfer
from ..reporting.claims import AA_VERDICTS, CLAIMS, COLUMNS, R, slope_over_r
from ..reporting.intervals import (
    ALPHA,
    Above,
    Below,
    Interval,
    Sample,
    Within,
    detectable_effect,
    detectable_margin,
    mean_ci,
    min_effect,
    t_critical,
)
from .common import AtLeast, cached_cell, epochs_text, interval_text, reading, write_files

COMMAND = "dvc repro studies/dvc.yaml:calibration"

# The published figures the benchmark is calibrated on. Real detectors on Cornell:
DETECTORS = (
    "image-wise vs held-out objects 96.0 vs 96.1 % (Chu et al., RA-L 2018)",
    "image-wise vs held-out objects 94.4 vs 91.0 % (Wang et al., 2019)",
    "GR-ConvNet 97.7 % image-wise (Kumra et al., 2020)",
)
# and the paper's baselines that describe the environment (Table II, grasp accuracy %): how hard
# the data is, and how much category skew costs plain federated averaging.
PAPER_TABLE_II = {
    ("Oracle", "IID"): 98.87,
    ("FedAvg", "IID"): 92.16,
    ("FedAvg", "r=0.25"): 84.67,
    ("FedAvg", "r=0.5"): 69.12,
    ("FedAvg", "r=0.75"): 54.96,
    ("FedAvg", "r=1.0"): 54.35,
    ("Ensemble", "r=1.0"): 52.33,
}
# Every other number of the paper is held out: a prediction, never used to choose the data or
# the budget.
HELD_OUT = (
    "every FOGL and FOGL-l row, FedProx, FedNova, FedDistill and FedDF, the local Ensemble at "
    "r < 1.0, and Tables III-VI"
)
RATIOS = tuple(float(r) for r in R)  # Table II's columns: IID, r = 0.25, 0.5, 0.75, 1.0
STEPS = tuple(f"fedavg_step:{a}->{b}" for a, b in zip(COLUMNS, COLUMNS[1:]))
# the claims' family (fogl.reporting.claims): the m of Holm's procedure
FAMILY_SIZE = sum(c.family for c in CLAIMS)
POWER_SEEDS = (3, 4, 5, 6, 8, 10)


def federated_statistics(fedavg: Sequence[float], ensemble_r1: float, oracle: float) -> dict:
    """The federated figures of one seed (or of the paper's Table II) from FedAvg at each of
    Table II's columns, the local Ensemble at r = 1.0 and the Oracle; every difference paired."""
    fed = [float(x) for x in fedavg]
    out = {f"fedavg:{col}": x for col, x in zip(COLUMNS, fed)}
    out["ensemble:r=1.0"] = float(ensemble_r1)
    out["fedavg_minus_oracle"] = fed[0] - oracle
    out["skew_drop"] = fed[0] - fed[-1]
    out["fedavg_slope"] = float(slope_over_r(fed))
    out.update({k: b - a for k, a, b in zip(STEPS, fed, fed[1:])})
    out["ensemble_minus_fedavg"] = float(ensemble_r1) - fed[-1]
    return out


def paper_figures() -> dict:
    """:func:`federated_statistics` on the paper's Table II, and its Oracle."""
    fed = [PAPER_TABLE_II[("FedAvg", col)] for col in COLUMNS]
    out = federated_statistics(
        fed, PAPER_TABLE_II[("Ensemble", "r=1.0")], PAPER_TABLE_II[("Oracle", "IID")]
    )
    out["image_wise"] = PAPER_TABLE_II[("Oracle", "IID")]
    return out


@dataclass(frozen=True)
class Target:
    """A calibration target: a figure (a key of :func:`seed_figures`), the rule its mean must
    meet, and the published figures it stands for. ``vetoes``: figures none of whose 95%
    intervals may lie wholly above 0 (else the target is not met, whatever its figure)."""

    label: str
    figure: str
    rule: AtLeast | Within | Below
    published: str
    vetoes: tuple[str, ...] = ()


def _paper(key: str) -> str:
    return f"{paper_figures()[key]:.2f}"


TARGETS = (
    Target(
        "Oracle: image-wise accuracy (%)",
        "image_wise",
        AtLeast(90.0),
        f"GR-ConvNet 97.7; Table II Oracle {_paper('image_wise')}",
    ),
    Target(
        "image-wise minus held-out objects (points)",
        "object_gap",
        Within(4.0),
        "96.0 vs 96.1 and 94.4 vs 91.0, gaps of -0.1 and 3.4",
    ),
    Target(
        "FedAvg IID minus the Oracle (points)",
        "fedavg_minus_oracle",
        AtLeast(-8.0),
        f"Table II {_paper('fedavg_minus_oracle')}",
    ),
    Target(
        "FedAvg IID minus FedAvg r = 1.0 (points)",
        "skew_drop",
        AtLeast(25.0),
        f"Table II {_paper('skew_drop')}",
    ),
    Target(
        "FedAvg falls over r: least-squares slope over r = 0 ... 1.0 (points per unit r)",
        "fedavg_slope",
        Below(0.0),
        f"Table II {_paper('fedavg_slope')}; steps " + " / ".join(_paper(k) for k in STEPS),
        vetoes=STEPS,
    ),
    Target(
        "local Ensemble minus FedAvg at r = 1.0 (points)",
        "ensemble_minus_fedavg",
        Within(10.0),
        f"Table II {_paper('ensemble_minus_fedavg')}",
    ),
)
# figures reported with their interval and no target
MEASURED = (
    ("image-wise minus leave-one-category-out (points)", "category_gap"),
    ("single-category transfer: own category minus the others (points)", "transfer_gap"),
)


def settled_above_zero(iv: Interval) -> bool:
    """A measured 95% interval that lies wholly above 0."""
    measured = iv.n >= 2 and not math.isnan(iv.half_width) and not iv.no_spread
    return measured and iv.low > 0


def target_reading(target: Target, ivs: dict[str, Interval]) -> str:
    """:func:`reading` of the target's figure; "not met" where a veto's interval lies wholly
    above 0."""
    if any(settled_above_zero(ivs[k]) for k in target.vetoes):
        return "not met"
    return reading(target.rule, ivs[target.figure])


# ---------------------------------------------------------------- the tasks


@dataclass
class StudyData:
    """What every task reads: the settings, the calibration draw's prepared data, each image's
    Cornell object and the number of object folds (the folds themselves are the seed's);
    ``data_dirs``: the folders the data came from, which key the cell cache (empty: no cache)."""

    settings: Settings
    data: Datasets
    n_folds: int
    short_rounds: int  # leave-one-category-out and the transfer: this many rounds (no target)
    data_dirs: tuple[str, ...] = ()
    objects: list[str] = field(init=False)
    heldout_objects: list[str] = field(init=False)
    _folds: dict = field(default_factory=dict, init=False, repr=False)
    _cache: CellCache | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.objects = object_names(self.data.cornell)
        self.heldout_objects = [] if self.data.heldout is None else object_names(self.data.heldout)
        if self.data_dirs:
            self._cache = CellCache(self.settings, self.data_dirs, 0.0)

    @property
    def categories(self) -> list[str]:
        return self.data.cornell.categories

    @property
    def heldout_categories(self) -> list[str]:
        return [] if self.data.heldout is None else self.data.heldout.categories

    @property
    def short(self) -> Settings:
        """The settings of leave-one-category-out and the transfer: ``short_rounds`` rounds of
        the study budget (the same steps a round), so that the study fits an hour."""
        return replace(self.settings, rounds=min(self.short_rounds, self.settings.rounds))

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


def _central(study: StudyData, seed: int, split, short: bool = False) -> dict:
    settings = study.short if short else study.settings
    res = central_run(settings, study.data, split, seed, study.steps(seed))
    return {
        "correct": res.correct,
        "categories": res.categories,
        "n_train": res.n_train,
        "n_steps": res.n_steps,
    }


def _image(study: StudyData, seed: int, short: bool = False) -> dict:
    n_held = 0 if study.data.heldout is None else len(study.data.heldout)
    return _central(study, seed, image_wise(study.partition(seed), n_held), short)


def _image_short(study: StudyData, seed: int) -> dict:
    """The image-wise model at the short schedule: what leave-one-category-out is read
    against."""
    return _image(study, seed, short=True)


def _objects(study: StudyData, seed: int, fold: int) -> dict:
    pool = pool_rows(study.partition(seed))
    split = object_wise(pool, study.objects, study.heldout_objects, study.folds(seed), fold)
    return _central(study, seed, split)


def _category(study: StudyData, seed: int, category: str) -> dict:
    pool = pool_rows(study.partition(seed))
    split = leave_category_out(pool, study.categories, study.heldout_categories, category)
    return _central(study, seed, split, short=True)


def _transfer(study: StudyData, seed: int, fold: int) -> dict:
    return unseen_transfer(
        study.short,
        study.data,
        seed,
        study.objects,
        study.heldout_objects,
        study.folds(seed),
        fold,
    )


def _cell(study: StudyData, seed: int, method: str, r: float, replica: int) -> dict:
    """A table cell on the calibration draw (kept in the cell cache where there is one)."""
    spec = CellSpec(method, r, seed=seed, replica=replica)
    res = cached_cell(spec, study.settings, study.data, study._cache)
    return {
        "cell": spec.label,
        "accuracy": res.accuracy,
        "start_accuracy": res.start_accuracy,
        "trained": res.trained,
        "n_test": res.n_test,
        "seconds": res.seconds,
    }


TASK_KINDS: dict[str, Callable[..., dict]] = {
    "image": _image,
    "image_short": _image_short,
    "objects": _objects,
    "category": _category,
    "transfer": _transfer,
    "cell": _cell,
}


def federated_cells(seed: int) -> list[CellSpec]:
    """The seed's federated cells: the local Ensemble at r = 1.0, FedAvg at each of Table II's
    columns, and the A/A replicas (:data:`fogl.experiments.paper.AA_CELLS`)."""
    cells = [CellSpec("ensemble", 1.0, seed=seed)]
    cells += [CellSpec("fedavg", r, seed=seed) for r in RATIOS]
    return cells + [replace(spec, seed=seed) for spec in AA_CELLS.values()]


def cell_task(spec: CellSpec) -> tuple:
    return ("cell", spec.seed, spec.method, float(spec.r), spec.replica)


def robot_categories(settings: Settings) -> list[str]:
    """The categories the robots hold (the first ``partition.n_robots``)."""
    p = settings.partition
    return list(p.robot_categories[: p.n_robots])


def study_tasks(seeds: Sequence[int], categories: Sequence[str], n_folds: int) -> list[tuple]:
    """Every task of the study, the longest kinds first (so a pool's workers end together)."""
    cells = [cell_task(c) for s in seeds for c in federated_cells(s)]
    tasks = [t for t in cells if t[2] == "ensemble"]
    tasks += [t for t in cells if t[2] != "ensemble"]
    tasks += [("image", s) for s in seeds]
    tasks += [("objects", s, f) for s in seeds for f in range(n_folds)]
    # the short schedule's (leave-one-category-out, the transfer) last
    tasks += [("transfer", s, f) for s in seeds for f in range(n_folds)]
    tasks += [("image_short", s) for s in seeds]
    tasks += [("category", s, c) for s in seeds for c in categories]
    return tasks


@dataclass(frozen=True)
class StudyJob:
    """What a pool worker loads: the params file (the study budget over ``calibration.seeds``,
    ``calibration.object_folds`` and ``.short_rounds``) and the calibration draw's prepared
    folders; ``cache``: keep the federated cells in the cell cache (keyed by the folders'
    bytes)."""

    params_path: str
    cornell_dir: str
    heldout_dir: str
    cache: bool = True

    def load(self) -> StudyData:
        p = Params.load(self.params_path)
        settings = Settings.from_params(p, calibration_budget(p))
        cfg = CalibrationConfig.from_params(p)
        data = Datasets.load(self.cornell_dir, None, self.heldout_dir)
        dirs = (self.cornell_dir, self.heldout_dir) if self.cache else ()
        return StudyData(settings, data, cfg.object_folds, cfg.short_rounds, dirs)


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


def federated_figures(results: dict, seed: int, oracle: float) -> dict:
    """One seed's federated figures (:func:`federated_statistics`), its A/A replicas and their
    differences from FedAvg, and the cells that did not train (final accuracy no better than
    the start model's)."""
    cells = {c: results[cell_task(c)] for c in federated_cells(seed)}

    def accuracy(method: str, r: float, replica: int = 0) -> float:
        return results[("cell", seed, method, float(r), replica)]["accuracy"]

    out = federated_statistics(
        [accuracy("fedavg", r) for r in RATIOS], accuracy("ensemble", 1.0), oracle
    )
    for col, spec in AA_CELLS.items():
        replica = accuracy(spec.method, spec.r, spec.replica)
        out[f"fedavg_replica:{col}"] = replica
        out[f"aa:{col}"] = replica - out[f"fedavg:{col}"]
    out["untrained_cells"] = [c.label for c, res in cells.items() if not res["trained"]]
    out["n_test_cells"] = cells[CellSpec("fedavg", 0.0, seed=seed)]["n_test"]
    out["federated_seconds"] = float(sum(res["seconds"] for res in cells.values()))
    return out


def seed_figures(results: dict, seed: int, categories: Sequence[str], n_folds: int) -> dict:
    """One seed's figures from its task results (the gaps paired within the seed)."""
    image, image_short = results[("image", seed)], results[("image_short", seed)]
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
        "image_short": image_short["n_steps"],
        "objects": [r["n_steps"] for r in folds],
        "category": [results[("category", seed, c)]["n_steps"] for c in categories],
    }
    figures = {
        "seed": seed,
        "image_wise": _accuracy(image["correct"]),
        "image_wise_short": _accuracy(image_short["correct"]),
        "image_wise_object_categories": _accuracy(image["correct"], on_object_cats),
        "object_wise": _accuracy(object_correct),
        "leave_category_out": float(np.mean(list(loco.values()))),
        "transfer_own": float(np.nanmean(np.diag(matrix))),
        "transfer_other": float(np.nanmean(matrix[off])),
    }
    figures["object_gap"] = figures["image_wise_object_categories"] - figures["object_wise"]
    figures["category_gap"] = figures["image_wise_short"] - figures["leave_category_out"]
    figures["transfer_gap"] = figures["transfer_own"] - figures["transfer_other"]
    figures.update(federated_figures(results, seed, figures["image_wise"]))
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
    """Whether every split of every seed took the image-wise split's optimiser steps at its
    schedule: held-out objects the study budget's, leave-one-category-out the short one's."""
    for p in per_seed:
        s = p["n_steps"]
        if any(n != s["image"] for n in s["objects"]) or any(
            n != s["image_short"] for n in s["category"]
        ):
            return False
    return True


_NOT_FIGURES = ("federated_seconds",)


def _summary(per_seed: list[dict]) -> dict[str, Interval]:
    keys = [k for k, v in per_seed[0].items() if isinstance(v, float) and k not in _NOT_FIGURES]
    return {k: mean_ci(p[k] for p in per_seed) for k in keys}


# ---------------------------------------------------------------- seeds and power


def pooled_sd(sds: Sequence[float]) -> float:
    """The standard deviation of equal-sized samples pooled: the root of their mean variance."""
    xs = [s for s in sds if s is not None and math.isfinite(s)]
    return math.sqrt(sum(s * s for s in xs) / len(xs)) if xs else math.nan


def power_row(sd: float, n: int, m: int = FAMILY_SIZE) -> dict:
    """The smallest paired effect ``n`` seeds settle when a statistic's per-seed values spread
    with standard deviation ``sd``: ``t * sd / sqrt(n)`` with ``t`` the two-sided critical t at
    5% (``per_claim``) and at 5% / ``m``, Holm's strictest step over a family of ``m``
    (``holm``) (:func:`fogl.reporting.intervals.min_effect`, as the claims report it)."""
    sample = Sample(0.0, sd, n, bool(math.isfinite(sd) and sd > 0))
    per_claim, holm = min_effect(sample), min_effect(sample, ALPHA / m)
    return {
        "n": n,
        "t": t_critical(ALPHA, n),
        "t_holm": t_critical(ALPHA / m, n),
        "per_claim": float(per_claim),
        "holm": float(holm),
    }


def power_table(
    sds: dict[str, float], ns: Sequence[int] = POWER_SEEDS, m: int = FAMILY_SIZE
) -> list[dict]:
    """:func:`power_row` per number of seeds, for each spread of ``sds`` (name -> sd)."""
    rows = []
    for n in ns:
        row = {"n": n, "t": t_critical(ALPHA, n), "t_holm": t_critical(ALPHA / m, n)}
        for name, sd in sds.items():
            r = power_row(sd, n, m)
            row[name] = {"per_claim": r["per_claim"], "holm": r["holm"]}
        rows.append(row)
    return rows


def aa_summary(per_seed: list[dict]) -> dict:
    """The A/A differences (replica 1 minus FedAvg, per column): per seed, their mean with its
    95% interval, their standard deviation over the seeds and how the check reads (a true
    difference of 0: expected inconclusive)."""
    out = {}
    for col in AA_CELLS:
        values = [p[f"aa:{col}"] for p in per_seed]
        sample = Sample.of(values)
        iv = sample.interval()
        verdict = Above(0.0).verdict(iv)
        out[col] = {
            "per_seed": {str(p["seed"]): p[f"aa:{col}"] for p in per_seed},
            "mean": iv.mean,
            "half_width": iv.half_width,
            "sd": float(sample.sd),
            "n": iv.n,
            "reading": AA_VERDICTS.get(verdict, verdict),
        }
    out["pooled_sd"] = pooled_sd([out[col]["sd"] for col in AA_CELLS])
    return out


def _power_lines(aa: dict, n_seeds: int) -> list[str]:
    m = FAMILY_SIZE
    spreads = {f"A/A {col}": aa[col]["sd"] for col in AA_CELLS}
    spreads["pooled"] = aa["pooled_sd"]
    lines = [
        "## Seeds and power",
        "",
        "**The A/A spread.** Per seed, FedAvg twice at the study budget: replica 1 redraws "
        "only the robots' training stream (batch orders, augmentation, dropout), with the same "
        "partition, start model and test images, so the true difference is 0 and its spread "
        f"over the seeds is the training noise of a paired difference ({n_seeds} seeds).",
        "",
        "| column | replica 1 minus FedAvg, per seed (points) | mean ± 95% CI | sd over seeds "
        "| reading |",
        "|---|---|---|---|---|",
    ]
    for col in AA_CELLS:
        a = aa[col]
        iv = Interval(a["mean"], a["half_width"], a["n"])
        seeds = ", ".join(f"{v:+.2f}" for v in a["per_seed"].values())
        lines.append(
            f"| {col} | {seeds} | {interval_text(iv)} | {_num(a['sd'])} | {a['reading']} |"
        )
    lines += [
        "",
        f"Pooled over the two columns: sd {_num(aa['pooled_sd'])} points.",
        "",
        "**Power.** Assumption: the per-seed values of a claim's statistic spread as the A/A "
        "difference does (sd s above). Then n seeds settle a paired effect of at least "
        "t * s / sqrt(n): t the two-sided 5% critical value of Student's t with n - 1 degrees "
        "of freedom for a claim on its own (the 95% interval), and at 5% / m under Holm's "
        f"strictest step over the family of the m = {m} claims (`fogl.reporting.claims`; the "
        "smallest p-value is compared with 0.05 / m). An effect smaller than the figure is not "
        "settled with that many seeds. A claim that averages several independent contrasts "
        "spreads less than one A/A difference; one whose runs are noisier than FedAvg's "
        "(FOGL's clusters, distillation) may spread more. The spread itself is estimated from "
        f"{n_seeds} seeds.",
        "",
        "| seeds n | t (95%) | t (Holm, 0.05 / m) | "
        + " | ".join(f"{name}: per claim / Holm (points)" for name in spreads)
        + " |",
        "|---|---|---|" + "---|" * len(spreads),
    ]
    table = power_table(spreads)
    for row in table:
        lines.append(
            f"| {row['n']} | {row['t']:.2f} | {row['t_holm']:.2f} | "
            + " | ".join(
                f"{_num(row[name]['per_claim'])} / {_num(row[name]['holm'])}" for name in spreads
            )
            + " |"
        )
    return lines


def _premise_power_lines(sd: float, candidates: dict | None) -> list[str]:
    """What the premise study's seeds detect at this A/A spread (its family of three), and how
    many seeds its 75 minutes allow at the chosen study budget."""
    from .budgets import study_seeds
    from .premise import FAMILY, SLOPE_FACTOR

    m = len(FAMILY)
    allowed = None if candidates is None else study_seeds(candidates)
    lines = [
        f"**The premise study's seeds.** Its family has m = {m} claims (F1-F3, "
        "`fogl.studies.premise`). The smallest true effect n seeds detect with 80 % power at "
        f"the pooled A/A spread above ({_num(sd)} points) in the two-sided test at 0.05, and "
        f"at 0.05 / {m} (Holm's strictest step); a slope over the five columns spreads "
        f"{SLOPE_FACTOR:.2f} times as much; F3's equivalence margin at a true 0 beside."
        + (
            ""
            if allowed is None
            else f" At the chosen study budget the 75 minutes allow {allowed['allowed']} seeds "
            f"({allowed['per_seed']:.1f} min a seed); the study runs over "
            f"{allowed['seeds']} (at least {allowed['fewest']})."
        ),
        "",
        "| seeds n | difference: per claim / Holm (points) | slope: per claim / Holm "
        "(points per unit r) | F3 margin (points) |",
        "|---|---|---|---|",
    ]
    for n in POWER_SEEDS:
        d = [
            detectable_effect(sd * k, n, a) for k in (1.0, SLOPE_FACTOR) for a in (ALPHA, ALPHA / m)
        ]
        lines.append(
            f"| {n} | {_num(d[0])} / {_num(d[1])} | {_num(d[2])} / {_num(d[3])} | "
            f"{_num(detectable_margin(sd, n))} |"
        )
    return lines


def _num(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.2f}"


# ---------------------------------------------------------------- the report


@dataclass(frozen=True)
class ReportPaths:
    markdown: Path
    json: Path
    figure: Path


def _published_lines() -> list[str]:
    paper = ", ".join(f"{row} {col} {value:.2f}" for (row, col), value in PAPER_TABLE_II.items())
    return [
        "**Published figures used.** Real detectors on Cornell: "
        + "; ".join(DETECTORS)
        + f". The paper's baselines in Table II (grasp accuracy, %): {paper}: they describe the "
        "environment (how hard the data is, how much category skew costs plain federated "
        "averaging). No other published figure is used: every other number of the paper "
        f"({HELD_OUT}) is held out, a prediction, and was never used to choose the data or the "
        "budget.",
    ]


def write_report(
    per_seed: list[dict],
    paths: ReportPaths,
    draw_seed: int,
    n_folds: int,
    settings: Settings,
    minutes: float,
    machine: str,
    single_object: Sequence[str],
    short_rounds: int | None = None,
    candidates: dict | None = None,
) -> str:
    """reports/calibration.md, its JSON and the mean transfer matrix's figure; returns the
    Markdown. ``short_rounds``: the rounds of leave-one-category-out and the transfer (default
    the budget's); ``candidates``: the budget candidates' record
    (``reports/budget_candidates.json``), rendered as the table of every candidate tried."""
    from ..reporting.figures import transfer_heatmap

    seeds = [p["seed"] for p in per_seed]
    ivs = _summary(per_seed)
    paper = paper_figures()
    first = per_seed[0]
    names = first["transfer_names"]
    train = settings.train
    steps = first["n_steps"]["image"]
    fixed = steps_held_fixed(per_seed)
    short = settings.rounds if short_rounds is None else min(short_rounds, settings.rounds)
    budget = settings.budget_now
    lines = [
        "# Calibration of the synthetic benchmark against published facts",
        "",
        f"Command: `{COMMAND}` ({len(seeds)} seeds: {', '.join(map(str, seeds))}; {minutes:.0f} "
        f"min on {machine}).",
        "",
        f"**Budget.** The study budget ({budget.text().split(', seeds')[0]}), over "
        f"`calibration.seeds`; leave-one-category-out and the single-category transfer, which "
        f"have no target, train {short} of its rounds (`calibration.short_rounds`) so that the "
        "stage fits an hour.",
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
        "every round, one optimiser; leave-one-category-out and the transfer "
        f"{short} rounds), scored once at the end:",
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
        f"alone; the mean over the categories; its gap compares the image-wise model trained "
        f"for the same {short} rounds;",
        f"* single-category transfer: per fold, each robot of the r = 1 partition trained alone "
        f"as the cells' robots train ({short} rounds of {epochs_text(train.epochs)}, "
        "the learning rate decayed every round) on its shard without the fold's objects, and "
        "scored on the fold's objects of every category, its own included: every image scored "
        "is of an object the model never trained on. Pooled over the folds; categories with a "
        "single object have no unseen object of their own and are left out.",
        "",
        f"**Steps held fixed.** Every central model takes the image-wise split's number of "
        f"optimiser steps ({steps} for seed {seeds[0]}: {settings.rounds} rounds x "
        f"{epochs_text(train.epochs)} over its {first['n_train']['image']} images at batch "
        f"{train.batch_size}; leave-one-category-out {first['n_steps']['image_short']}, the "
        f"image-wise split's steps over {short} rounds), whatever its training set's size: each "
        "round runs as many whole epochs as fit and the rest of its steps on a random subset"
        + (". Checked: every split of every seed took them." if fixed else ".")
        + ("" if fixed else " **Not every split took them** (see the JSON's `n_steps`)."),
        "",
        "**Federated cells.** Table II's cells on this draw at the study budget, per seed (the "
        "seed's partition at each r, its start model, the test split and every held-out view "
        f"scored: {first['n_test_cells']} images): FedAvg at "
        "r = 0 (IID), 0.25, 0.5, 0.75 and 1.0, the local Ensemble at r = 1.0 (each robot "
        "trained alone, the outputs averaged), and the A/A replicas (FedAvg at IID and r = 1.0 "
        "with only the robots' training stream redrawn). A difference is paired within a seed; "
        "the Oracle is the image-wise model.",
        "",
        *_published_lines(),
        "",
        "Each figure: the mean over the seeds ± the half-width of its 95% interval (Student t "
        "over the seeds), a difference paired within a seed. A target is met or not by the "
        "mean; one whose interval reaches past its threshold reads *met by the mean only*. "
        "FedAvg's fall over r is met by its slope, and not met wherever a step's interval lies "
        "wholly above 0 (a rise the seeds settle).",
        "",
        "| target | figure | published | ours | reading |",
        "|---|---|---|---|---|",
    ]
    targets = []
    for t in TARGETS:
        iv = ivs[t.figure]
        verdict = target_reading(t, ivs)
        record = {
            "label": t.label,
            "figure": t.figure,
            "rule": t.rule.describe(),
            "published": t.published,
            "paper": paper.get(t.figure),
            "mean": iv.mean,
            "half_width": iv.half_width,
            "n": iv.n,
            "reading": verdict,
        }
        if t.vetoes:
            record["vetoes"] = {
                k: {
                    "mean": ivs[k].mean,
                    "half_width": ivs[k].half_width,
                    "wholly_above_0": settled_above_zero(ivs[k]),
                }
                for k in t.vetoes
            }
        targets.append(record)
        veto = ", and no step's 95% interval wholly above 0" if t.vetoes else ""
        lines.append(
            f"| {t.label} {t.rule.describe()}{veto} | `{t.figure}` | {t.published} | "
            f"{interval_text(iv)} | {verdict} |"
        )
    lines += [
        "",
        "FedAvg over r and the local Ensemble (grasp accuracy %, and each step's paired "
        "difference):",
        "",
        "| cell | " + " | ".join(COLUMNS) + " |",
        "|---|" + "---|" * len(COLUMNS),
        "| FedAvg, ours | " + " | ".join(interval_text(ivs[f"fedavg:{c}"]) for c in COLUMNS) + " |",
        "| FedAvg, paper | "
        + " | ".join(f"{PAPER_TABLE_II[('FedAvg', c)]:.2f}" for c in COLUMNS)
        + " |",
        "| FedAvg step from the column before, ours | - | "
        + " | ".join(
            interval_text(ivs[k]) + (" (wholly above 0)" if settled_above_zero(ivs[k]) else "")
            for k in STEPS
        )
        + " |",
        "| local Ensemble, ours | "
        + " | ".join("" for _ in COLUMNS[:-1])
        + " | "
        + interval_text(ivs["ensemble:r=1.0"])
        + " |",
        "| local Ensemble, paper | "
        + " | ".join("" for _ in COLUMNS[:-1])
        + " | "
        + f"{PAPER_TABLE_II[('Ensemble', 'r=1.0')]:.2f} |",
        "",
    ]
    untrained = [(p["seed"], c) for p in per_seed for c in p["untrained_cells"]]
    lines.append(
        "Every federated cell trained (its final accuracy above its start model's)."
        if not untrained
        else "Cells that did not train (final accuracy no better than the start model's): "
        + "; ".join(f"{c}, seed {s}" for s, c in untrained)
        + "."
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
    aa = aa_summary(per_seed)
    lines += [""] + _power_lines(aa, len(seeds))
    lines += [""] + _premise_power_lines(aa["pooled_sd"], candidates)
    if candidates is not None:
        from .budgets import render

        lines += [""] + render(candidates)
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
    spreads = {f"aa:{col}": aa[col]["sd"] for col in AA_CELLS} | {"pooled": aa["pooled_sd"]}
    record = {
        "command": COMMAND,
        "generate_seed": draw_seed,
        "seeds": seeds,
        "object_folds": n_folds,
        "short_rounds": short,
        "budget": {**vars(budget), "seeds": list(budget.seeds)},
        "single_object_categories": list(single_object),
        "steps_held_fixed": fixed,
        "published": {
            "detectors": list(DETECTORS),
            "table2": {f"{row}|{col}": v for (row, col), v in PAPER_TABLE_II.items()},
            "held_out": HELD_OUT,
        },
        "summary": {
            k: {"mean": v.mean, "half_width": v.half_width, "n": v.n} for k, v in ivs.items()
        },
        "targets": targets,
        "paper_figures": paper,
        "aa": aa,
        "power": {
            "assumption": "the per-seed spread of a claim's statistic equals the A/A spread",
            "alpha": ALPHA,
            "family_size": FAMILY_SIZE,
            "spreads": spreads,
            "table": power_table(spreads),
        },
        "transfer": {"names": names, "mean_matrix": matrix.tolist()},
        "per_seed": per_seed,
    }
    write_files(paths.markdown, paths.json, text, record)
    transfer_heatmap(
        matrix, names, paths.figure, f"Lone category models on unseen objects, seeds {seeds}"
    )
    return text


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
