"""dvc.yaml agrees with the library and params.yaml (cheap checks, no DVC run)."""

from pathlib import Path

import yaml

from fogl.tables import sweep_groups

ROOT = Path(__file__).resolve().parents[1]
DVC = yaml.safe_load((ROOT / "dvc.yaml").read_text())
PARAMS = yaml.safe_load((ROOT / "params.yaml").read_text())


def test_sweep_stages_match_the_library_groups():
    assert DVC["stages"]["cells"]["foreach"] == list(sweep_groups())
    deps = DVC["stages"]["tables"]["deps"]
    assert [d for d in deps if d.startswith("results/cells/")] == [f"results/cells/{g}" for g in sweep_groups()]


def test_stage_scripts_and_deps_exist():
    for name, stage in DVC["stages"].items():
        stage = stage.get("do", stage)
        script = stage["cmd"].split()[1]
        assert (ROOT / script).is_file(), (name, script)
        for dep in stage.get("deps", []):
            if dep.startswith(("fogl/", "stages/")):
                assert (ROOT / dep).exists(), (name, dep)


def test_declared_params_exist():
    for name, stage in DVC["stages"].items():
        stage = stage.get("do", stage)
        for key in stage.get("params", []):
            node = PARAMS
            for part in key.split("."):
                assert part in node, (name, key)
                node = node[part]


def test_focus_path_does_not_feed_the_tables():
    """`dvc exp run -S r=...` must leave the sweep cached: no sweep stage reads r or the focus shards."""
    for name in ("cells", "tables"):
        stage = DVC["stages"][name].get("do", DVC["stages"][name])
        assert "r" not in stage.get("params", []) and "algorithm" not in stage.get("params", [])
        assert "data/shards" not in stage.get("deps", [])
