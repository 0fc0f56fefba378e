"""Finished cells kept across runs: a resumed sweep redoes only the unfinished cells and gives
the same records and model bytes as an uninterrupted one; the cache never serves a result for
changed params, data or code."""

import json
from dataclasses import replace
from pathlib import Path

import pytest

from fogl.experiments import CellSpec
from fogl.experiments import pool as pool_module
from fogl.experiments.cache import CellCache
from fogl.experiments.pool import PoolJob, run_cells
from fogl.experiments.spec import CellResult

from .test_cells import PARAMS, TINY
from .tiny import tiny_prepared, tiny_settings

SPECS = [CellSpec("fedavg", 1.0), CellSpec("fedavg", 1.0, "fogl"), CellSpec("ensemble", 0.0)]


@pytest.fixture(scope="module")
def prepared_dir(tmp_path_factory):
    from fogl.data.prepared import write_prepared

    d = tmp_path_factory.mktemp("prepared") / "cornell"
    p = tiny_prepared()
    write_prepared(d, list(p.rgb), list(p.depth), list(p.rectangles), p.index, p.meta)
    return d


def _cache(root, prepared_dir, **overrides):
    return CellCache(tiny_settings(**overrides), (prepared_dir,), 20.0, root=root)


def _sweep(specs, prepared_dir, tmp: Path, cache, monkeypatch):
    """(results, the specs computed rather than taken from the cache) of one in-process sweep."""
    computed = []
    real_run = pool_module._run

    def counting_run(spec):
        computed.append(spec)
        return real_run(spec)

    monkeypatch.setattr(pool_module, "_run", counting_run)
    models = tmp / "models"
    job = PoolJob(
        str(PARAMS), "sweep", str(prepared_dir), None, tuple(TINY.items()), str(models), 20.0
    )
    return run_cells(specs, job, workers=1, cache=cache), computed


def _records(results):
    # what stages/cells.py writes to cells.json, and the saved models' bytes
    records = [r.summary() | {"history": r.history, "fogl": r.fogl} for r in results]
    models = {Path(f).name: Path(f).read_bytes() for r in results for f in r.model_files}
    return json.dumps(records, sort_keys=True), models


def test_resumed_sweep_redoes_only_unfinished_cells(tmp_path, prepared_dir, monkeypatch):
    full, computed = _sweep(
        SPECS, prepared_dir, tmp_path / "a", _cache(tmp_path / "ca", prepared_dir), monkeypatch
    )
    assert len(computed) == 3
    # an interrupted sweep finished two cells; the rerun computes only the third
    cache = _cache(tmp_path / "cb", prepared_dir)
    _sweep(SPECS[:2], prepared_dir, tmp_path / "b1", cache, monkeypatch)
    resumed, computed = _sweep(SPECS, prepared_dir, tmp_path / "b2", cache, monkeypatch)
    assert computed == [SPECS[2]]
    assert _records(resumed) == _records(full)
    assert all(r.model_files for r in resumed)
    # and a third run computes nothing
    _, computed = _sweep(SPECS, prepared_dir, tmp_path / "b3", cache, monkeypatch)
    assert computed == []


def _result(spec):
    history = [{"round": 0, "accuracy": 50.0, "bytes_down": 1, "bytes_up": 2, "mean_loss": 0.1}]
    return CellResult.from_history(spec, 50.0, history, seconds=1.5)


def test_cache_misses_on_changed_params_data_or_code(tmp_path, prepared_dir):
    code = tmp_path / "code"
    code.mkdir()
    (code / "module.py").write_text("x = 1\n")
    data = tmp_path / "data"
    data.mkdir()
    (data / "rgb.npy").write_bytes(b"\x00\x01")

    def cache(**overrides):
        return CellCache(
            tiny_settings(**overrides), (data,), 20.0, root=tmp_path / "c", code_dirs=(code,)
        )

    spec = SPECS[0]
    cache().store(_result(spec))
    kept = cache().load(spec, None)
    assert kept is not None and kept.accuracy == 50.0 and kept.seconds == 1.5
    assert cache().load(SPECS[1], None) is None  # another cell
    assert cache(**{"train.lr": 0.003}).load(spec, None) is None  # a param
    assert cache().load(replace(spec, seed=1), None) is None  # another seed
    (data / "rgb.npy").write_bytes(b"\x00\x02")  # the data
    assert cache().load(spec, None) is None
    (data / "rgb.npy").write_bytes(b"\x00\x01")
    assert cache().load(spec, None) is not None
    (code / "module.py").write_text("x = 2\n")  # the code
    assert cache().load(spec, None) is None
    (code / "module.py").write_text("x = 1\n")
    assert (
        CellCache(tiny_settings(), (data,), 5.0, root=tmp_path / "c", code_dirs=(code,)).load(
            spec, None
        )
        is None
    )  # the model-size cap decides which model files exist
