"""What the studies share: the prepared data a study runs on, its settings (the params with a
study's overrides), its cells run once and kept in the cell cache, a process pool of workers
holding all of it, and the report's number formats and strict JSON.

A study's tasks are plain tuples; a task function ``fn(context, task) -> dict`` runs one, in a
pool worker (:func:`run_tasks` with two or more workers) or in this process (one worker, or a
:class:`StudyContext` built in memory, as the tests do)."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..config import Budget, Params
from ..experiments.cache import CACHE_DIR, CellCache
from ..experiments.run import Datasets, run_cell
from ..experiments.settings import Settings
from ..experiments.spec import CellResult, CellSpec
from ..io import atomic_file
from ..reporting.intervals import NO_SPREAD, Interval


@dataclass(frozen=True)
class DataDirs:
    """The prepared folders a study reads: Cornell (robots, test split, the ``others`` set), its
    held-out views and, where a study needs it, the Jacquard-layout set."""

    cornell: str
    heldout: str | None = None
    jacquard: str | None = None

    def load(self) -> Datasets:
        return Datasets.load(self.cornell, self.jacquard, self.heldout)

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(p for p in (self.cornell, self.jacquard, self.heldout) if p)


@dataclass
class StudyContext:
    """One process's view of a study: the params and the budget (every run's settings derive
    from them; ``seeds`` in place of the budget's where the study has its own), the data, and
    where finished cells are kept (``data_dirs``: the folders the data came from, which key the
    cache; empty: no cache, as for data built in memory)."""

    params: Params
    data: Datasets
    budget: str  # study | sweep
    seeds: tuple[int, ...] | None = None
    judged: bool = False  # FOGL's eliminations judged on the test set (Settings.judged)
    data_dirs: tuple[str, ...] = ()
    cache_root: Path = CACHE_DIR
    _settings: dict = field(default_factory=dict, init=False, repr=False)
    _caches: dict = field(default_factory=dict, init=False, repr=False)

    def settings(self, overrides: dict | None = None) -> Settings:
        """The settings with ``overrides`` (dotted key -> value) applied to the params."""
        key = tuple(sorted((overrides or {}).items()))
        if key not in self._settings:
            p = self.params.with_overrides(dict(key))
            settings = Settings.from_params(p, Budget.from_params(p, self.budget, self.seeds))
            self._settings[key] = settings.judged() if self.judged else settings
        return self._settings[key]

    def cache(self, overrides: dict | None = None) -> CellCache | None:
        """Where the cells at the settings with ``overrides`` are kept (None: no cache)."""
        if not self.data_dirs:
            return None
        key = tuple(sorted((overrides or {}).items()))
        if key not in self._caches:
            settings = self.settings(overrides)
            self._caches[key] = CellCache(settings, self.data_dirs, 0.0, self.cache_root)
        return self._caches[key]

    def cell(self, spec: CellSpec, overrides: dict | None = None) -> CellResult:
        """``spec`` run at the settings with ``overrides``, or its kept result: a cell two
        studies (or two runs of one) share runs once."""
        return cached_cell(spec, self.settings(overrides), self.data, self.cache(overrides))


def cached_cell(
    spec: CellSpec, settings: Settings, data: Datasets, cache: CellCache | None
) -> CellResult:
    """``run_cell``, or the result ``cache`` keeps for the same spec, settings, data and code;
    a new result is kept (its record only: no model files)."""
    if cache is not None:
        kept = cache.load(spec, None)
        if kept is not None:
            return kept
    result = run_cell(spec, settings, data)
    result.states = []
    if cache is not None:
        cache.store(result)
    return result


def outcome(result: CellResult) -> dict:
    """What a study keeps of a cell: its final and start accuracy, whether it trained, its test
    set's size, its curve and its wall time."""
    return {
        "accuracy": result.accuracy,
        "start_accuracy": result.start_accuracy,
        "trained": result.trained,
        "n_test": result.n_test,
        "history": result.history,
        "seconds": result.seconds,
    }


@dataclass(frozen=True)
class StudyJob:
    """What a pool worker loads: the params file, the budget (and the study's own seeds, if
    any) and the prepared folders."""

    params_path: str
    data: DataDirs
    budget: str  # study | sweep
    seeds: tuple[int, ...] | None = None
    judged: bool = False  # FOGL's eliminations judged on the test set
    cache: bool = True  # keep finished cells (StudyContext.cell) in the cell cache

    def load(self) -> StudyContext:
        dirs = self.data.paths if self.cache else ()
        params, data = Params.load(self.params_path), self.data.load()
        return StudyContext(params, data, self.budget, self.seeds, self.judged, dirs)


_WORKER: dict = {}


def _init(job: StudyJob, fn: Callable) -> None:
    import torch

    from ..compute import deterministic_cuda

    context = job.load()
    settings = context.settings()
    torch.set_num_threads(settings.torch_threads)
    if settings.device == "cuda" and settings.deterministic:
        deterministic_cuda()
    _WORKER.update(context=context, fn=fn)


def _task(task: tuple) -> tuple[tuple, dict]:
    return task, _WORKER["fn"](_WORKER["context"], task)


def run_tasks(
    fn: Callable[[StudyContext, tuple], dict],
    tasks: Sequence[tuple],
    source: StudyJob | StudyContext,
    workers: int,
    desc: str,
) -> tuple[dict, float]:
    """``{task: fn(context, task)}`` over ``tasks`` (in the order given: put the longest first),
    and the minutes it took: on a pool of ``workers`` processes for a :class:`StudyJob` (``fn``
    must be a module-level function), in this process for a :class:`StudyContext` or one
    worker."""
    from ..experiments.pool import study_results

    t0 = time.perf_counter()
    if isinstance(source, StudyContext) or workers <= 1 or len(tasks) <= 1:
        if isinstance(source, StudyJob):
            _init(source, fn)
            context = _WORKER["context"]
        else:
            context = source
        results = {task: fn(context, task) for task in tasks}
    else:
        results = study_results(_task, list(tasks), workers, _init, (source, fn), desc)
    return results, (time.perf_counter() - t0) / 60


# ---------------------------------------------------------------- targets and report helpers


@dataclass(frozen=True)
class AtLeast:
    """The target: the figure is at least ``threshold``."""

    threshold: float

    def holds_at(self, x: float) -> bool:
        return x >= self.threshold

    def describe(self) -> str:
        return f">= {self.threshold:g}"


def reading(rule, iv: Interval) -> str:
    """How a target reads: met or not by the mean; "met by the mean only" where the interval
    reaches past the threshold; an interval of zero width is "no spread measured", one seed "no
    interval". ``rule``: anything with ``holds_at(x)`` (:class:`AtLeast`,
    :class:`~fogl.reporting.intervals.Within`, :class:`~fogl.reporting.intervals.Below`)."""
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


def finite(obj):
    """``obj`` with NaN and infinities as None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj


def write_files(markdown: Path, json_path: Path, text: str, record: dict) -> None:
    """The Markdown report and its JSON record, each written whole or not at all."""
    markdown.parent.mkdir(parents=True, exist_ok=True)
    json_path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(markdown) as f:
        f.write(text)
    with atomic_file(json_path) as f:
        f.write(json.dumps(finite(record), indent=1) + "\n")


def epochs_text(n: int) -> str:
    return f"{n} local epoch" + ("" if n == 1 else "s")
