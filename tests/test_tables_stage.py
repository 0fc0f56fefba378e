"""The tables stage over several seeds, on made-up cell records (no training): entries are means
with intervals, claims are paired per seed, the A/A checks carry the replica's noise, a seed that
did not train is left out of a claim and named, and a missing run is an error that names it."""

import csv
import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import yaml

from fogl.experiments.paper import sweep_groups

ROOT = Path(__file__).resolve().parents[1]
SEEDS = (0, 1, 2)


def _record(spec, accuracy: float) -> dict:
    fogl = None
    if spec.variant != "none":
        fogl = {
            "clusters": [[0, 1], [2]],
            "dominant_categories": ["a", "b", "c"],
            "step1_rounds": 2,
            "step1_by_rule": spec.seed != 1,
            "step1": [
                {"eliminated": {"1": 0}, "bandwidth": 40.0},
                {"eliminated": {}, "bandwidth": 60.0},
            ],
            "eliminated": [],
        }
    return {
        **asdict(spec),
        "cell": spec.label,
        "accuracy": accuracy,
        "n_test": 1246,
        "start_accuracy": 0.0,
        "trained": accuracy > 0.0,
        "bytes_down": 10,
        "bytes_up": 5,
        "history": [{"round": 0, "accuracy": accuracy}],
        "fogl": fogl,
        "models_note": "",
    }


def _write(tmp_path: Path, accuracy, drop: tuple | None = None) -> None:
    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    params["sweep_budget"]["seeds"] = list(SEEDS)
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(params))
    for group, specs in sweep_groups(SEEDS).items():
        out = tmp_path / "results" / "cells" / group
        out.mkdir(parents=True)
        cells = [_record(s, accuracy(s)) for s in specs if (s.label, s.seed) != drop]
        (out / "cells.json").write_text(json.dumps({"group": group, "cells": cells}))


def _tables(tmp_path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "stages" / "tables.py")],
        cwd=tmp_path,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
    )


def test_tables_over_seeds(tmp_path):
    rng = np.random.default_rng(0)
    shift = {s: rng.normal(0, 3) for s in SEEDS}  # shared within a seed
    # FedNova is FedAvg exactly, FOGL exactly 5 points better than its base in every seed; the
    # A/A replica (FedAvg with its training stream redrawn) has noise of its own
    noise = {}

    def accuracy(spec):
        base = spec.method if spec.method != "fednova" else "fedavg"
        key = (base, spec.r, spec.backbone, spec.init, spec.seed, spec.replica)
        noise.setdefault(key, rng.normal(0, 2))
        return 50.0 + shift[spec.seed] + noise[key] + (5.0 if spec.variant != "none" else 0.0)

    _write(tmp_path, accuracy)
    done = _tables(tmp_path)
    assert done.returncode == 0, done.stderr
    assert "of 22 claims at 95%" in done.stdout and "Holm (m = 22)" in done.stdout
    assert "A/A checks (expected inconclusive): IID " in done.stdout
    with (tmp_path / "reports" / "tables" / "table2.csv").open() as f:
        rows = {(r["algorithm"], r["column"]): r for r in csv.DictReader(f)}
    fedavg = rows[("FedAvg", "IID")]
    assert fedavg["n_seeds"] == "3" and float(fedavg["ci95"]) > 0
    assert rows[("FedAvg", "IID")]["mean"] == rows[("FedNova", "IID")]["mean"]
    claims = json.loads((tmp_path / "reports" / "tables" / "claims.json").read_text())
    assert all(c["n_seeds"] == 3 and c["left_out"] == {} for c in claims)
    # +5 in every seed exactly: a zero-width interval, which measured no noise and decides
    # nothing, per claim or under Holm
    (table3,) = [c for c in claims if c["id"] == "III.gain"]
    assert table3["ours_mean"] == pytest.approx(5.0) and table3["ours_ci95"] == pytest.approx(0)
    assert table3["verdict"] == table3["holm_verdict"] == "no spread measured"
    assert table3["min_effect"] is None and table3["holm_m"] == 22
    # the A/A checks: outside the family, real noise, reported as they come out
    aa = [c for c in claims if c["aa_check"]]
    assert [c["id"] for c in aa] == ["AA.IID", "AA.r=1.0"]
    for c in aa:
        assert c["ours_ci95"] > 0 and c["p_value"] is not None and c["holm_verdict"] is None
        assert c["verdict"] in ("inconclusive", "above 0", "below 0")
    assert sum(c["family"] for c in claims) == 22
    md = (tmp_path / "reports" / "tables" / "table2.md").read_text()
    assert " ± " in md and "1246 test images" in md and "1.4 points" in md
    text = (tmp_path / "reports" / "tables" / "claims.md").read_text()
    assert "m = 22" in text and "The A/A checks (outside the family)" in text


def test_cells_that_did_not_train_are_shown_as_such(tmp_path):
    # ResNet-50 never trains; AlexNet's FedAvg fails in seed 1 only
    def accuracy(spec):
        failed = spec.backbone == "resnet50" or (
            spec.backbone == "alexnet" and spec.method == "fedavg" and spec.seed == 1
        )
        return 0.0 if failed else 50.0 + spec.seed

    _write(tmp_path, accuracy)
    done = _tables(tmp_path)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "reports" / "tables"
    md = (out / "table6.md").read_text()
    fedavg = next(line for line in md.splitlines() if line.startswith("| FedAvg |"))
    assert (
        fedavg.split(" | ")[1:5] == ["34.00 ± 73.19 †1", "34.00 ± 73.19 †1"] + ["not trained"] * 2
    )
    assert "0.00" not in md and "*not trained*: in every seed" in md
    with (out / "table6.csv").open() as f:
        rows = {(r["algorithm"], r["column"]): r for r in csv.DictReader(f)}
    assert rows[("Oracle", "resnet50/IID")]["not_trained"] == "3"
    assert rows[("FedAvg", "alexnet/IID")]["not_trained"] == "1"
    assert rows[("FedAvg", "grconvnet/IID")]["not_trained"] == "0"
    assert "not trained" not in (out / "table2.md").read_text()  # no GR-ConvNet cell failed
    assert "*not trained*" in (out / "paper_vs_ours.md").read_text()
    assert "$^\\dagger$1" in (out / "table6.tex").read_text()
    assert "not trained in any seed" in done.stdout
    # a claim leaves out, and names, the seeds in which an entry it reads did not train
    claims = {c["id"]: c for c in json.loads((out / "claims.json").read_text())}
    resnet = claims["VI.baselines.resnet50"]
    assert resnet["n_seeds"] == 0 and sorted(resnet["left_out"]) == ["0", "1", "2"]
    assert resnet["left_out"]["0"].startswith("Table VI FOGL-Avg resnet50/IID, ")
    assert resnet["left_out"]["0"].endswith(" and 9 more did not train")  # 12 entries
    assert resnet["ours_mean"] is None and resnet["verdict"] == "inconclusive"
    alexnet = claims["VI.baselines.alexnet"]
    assert alexnet["n_seeds"] == 2 and alexnet["seeds_used"] == [0, 2]
    assert alexnet["left_out"] == {  # FedAvg and FOGL-Avg (on FedAvg) failed in seed 1
        "1": "Table VI FOGL-Avg alexnet/IID, Table VI FOGL-Avg alexnet/r=1.0, "
        "Table VI FedAvg alexnet/IID and 1 more did not train"
    }
    assert claims["II.falls"]["n_seeds"] == 3  # reads no failed entry
    md = (out / "claims.md").read_text()
    assert "2 (seed 1 left out)" in md
    assert "(VI.baselines.alexnet): seed 1 left out: Table VI FOGL-Avg alexnet/IID" in md


def test_a_missing_run_is_named(tmp_path):
    spec = sweep_groups(SEEDS)["table3"][5]
    _write(tmp_path, lambda s: 50.0, drop=(spec.label, 2))
    done = _tables(tmp_path)
    assert done.returncode == 2
    assert f"no result of {spec.label}|seed=2" in done.stderr
    assert not (tmp_path / "reports" / "tables").exists()
