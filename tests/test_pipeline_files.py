"""dvc.yaml and studies/dvc.yaml agree with the library and params.yaml (cheap checks, no DVC
run)."""

import ast
import re
from pathlib import Path

import pytest
import yaml

from fogl.experiments.paper import sweep_groups
from tools.scripts import load_script

ROOT = Path(__file__).resolve().parents[1]
DVC = yaml.safe_load((ROOT / "dvc.yaml").read_text())
STUDIES = yaml.safe_load((ROOT / "studies" / "dvc.yaml").read_text())
PARAMS = yaml.safe_load((ROOT / "params.yaml").read_text())
# every stage of both files: the studies' named as DVC names them from the root
STAGES = {
    **{name: stage.get("do", stage) for name, stage in DVC["stages"].items()},
    **{f"studies/dvc.yaml:{name}": stage for name, stage in STUDIES["stages"].items()},
}


def test_sweep_stages_match_the_library_groups():
    assert DVC["stages"]["cells"]["foreach"] == list(sweep_groups())
    deps = DVC["stages"]["tables"]["deps"]
    assert [d for d in deps if d.startswith("results/cells/")] == [
        f"results/cells/{g}" for g in sweep_groups()
    ]


def test_stage_scripts_and_deps_exist():
    for name, stage in STAGES.items():
        script = stage["cmd"].split()[1]
        assert (ROOT / script).is_file(), (name, script)
        for dep in stage.get("deps", []):
            if dep.startswith(("fogl/", "stages/", "studies/")):
                assert (ROOT / dep).exists(), (name, dep)


def test_declared_params_exist():
    for name, stage in STAGES.items():
        for key in stage.get("params", []):
            node = PARAMS
            for part in key.split("."):
                assert part in node, (name, key)
                node = node[part]


def test_focus_path_does_not_feed_the_tables():
    """`dvc exp run -S r=...` must leave the sweep cached: no sweep stage reads r or the focus
    shards."""
    for name in ("cells", "tables"):
        stage = DVC["stages"][name].get("do", DVC["stages"][name])
        assert "r" not in stage.get("params", []) and "algorithm" not in stage.get("params", [])
        assert "data/shards" not in stage.get("deps", [])


# ---------------------------------------------------------------- deps and params that cannot drift


def _module_file(name: str) -> Path | None:
    base = ROOT.joinpath(*name.split("."))
    for f in (base / "__init__.py", base.with_suffix(".py")):
        if f.is_file():
            return f
    return None


def _imported_names(path: Path) -> list[str]:
    """Every module an ``import`` statement of ``path`` names, at any depth of the file (a
    function-level import runs when the stage calls that function, so it counts)."""
    package = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    if path.name != "__init__.py":
        package = package.rpartition(".")[0]
    else:
        package = package[: -len(".__init__")]
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(parts + ([module] if module else []))
            names += [module] + [f"{module}.{a.name}" for a in node.names]
    return names


def import_closure(script: str) -> set[str]:
    """The files of ``fogl/`` a stage script runs: its imports, theirs, and every package
    ``__init__`` on the way; plus the data files those modules open beside themselves."""
    seen: set[Path] = set()
    todo = [ROOT / script]
    while todo:
        for name in _imported_names(todo.pop()):
            parts = name.split(".")
            if parts[0] != "fogl":
                continue
            for k in range(1, len(parts) + 1):
                f = _module_file(".".join(parts[:k]))
                if f is not None and f not in seen:
                    seen.add(f)
                    todo.append(f)
    files = {str(f.relative_to(ROOT)) for f in seen}
    for f in seen:  # package data: Path(__file__).with_name("table.csv")
        for data in re.findall(r'with_name\("([^"]+)"\)', f.read_text()):
            files.add(str((f.parent / data).relative_to(ROOT)))
    return files


def _stages():
    yield from STAGES.items()


def _outs(stages: dict) -> set[str]:
    outs = set()
    for stage in stages.values():
        stage = stage.get("do", stage)
        for kind in ("outs", "metrics", "plots"):
            for o in stage.get(kind, []):
                outs.add(o if isinstance(o, str) else next(iter(o)))
    return outs


def test_studies_run_from_the_root_and_never_with_the_default_repro():
    """A studies stage runs with the repository root as its working directory (its paths and
    params.yaml the root's); no stage of dvc.yaml depends on a study's output, so `dvc repro`
    (dvc.yaml's stages and what they depend on) never runs a study; no output has two stages."""
    for name, stage in STUDIES["stages"].items():
        assert stage.get("wdir") == "..", name
        assert stage["cmd"].split()[1].startswith("studies/stages/"), name
    studies = _outs(STUDIES["stages"])
    for name, stage in DVC["stages"].items():
        deps = stage.get("do", stage).get("deps", [])
        assert not [d for d in deps if d in studies or d.startswith("studies/")], name
    assert not studies & _outs(DVC["stages"])
    assert all(o.startswith(("data/calibration/", "reports/")) for o in studies)


def _script(stage: dict) -> str:
    return stage["cmd"].split()[1]


def deps_drift(stage: dict) -> list[str]:
    """What is wrong with a stage's ``fogl/`` deps: a file it runs that no dep covers, or a dep
    (file or folder) that holds a module it does not run."""
    closure = import_closure(_script(stage))
    deps = [d.rstrip("/") for d in stage.get("deps", []) if d.startswith("fogl/")]
    problems = [
        f"{f} is run but not a dep"
        for f in sorted(closure)
        if not any(f == d or f.startswith(d + "/") for d in deps)
    ]
    for d in deps:
        path = ROOT / d
        modules = [str(p.relative_to(ROOT)) for p in path.rglob("*.py")] if path.is_dir() else [d]
        extra = [m for m in modules if m not in closure]
        if extra:
            problems.append(f"dep {d} holds {extra}, which the stage does not run")
    return problems


def params_read(stage: dict) -> set[str]:
    """The dotted params.yaml keys a stage script's ``read_params`` reads."""
    from fogl.config import Params

    module = load_script(_script(stage))
    p = Params.load(ROOT / "params.yaml")
    module.read_params(p)
    return p.reads


def params_drift(stage: dict) -> list[str]:
    listed = [str(k) for k in stage.get("params", [])]
    reads = params_read(stage)
    covered = lambda key, entry: key == entry or key.startswith(entry + ".")  # noqa: E731
    problems = [
        f"reads {k} but does not list it"
        for k in sorted(reads)
        if not any(covered(k, e) for e in listed)
    ]
    problems += [
        f"lists {e} but reads nothing under it"
        for e in listed
        if not any(covered(k, e) for k in reads)
    ]
    return problems


@pytest.mark.parametrize("name", list(STAGES))
def test_stage_deps_are_what_the_stage_runs(name):
    assert deps_drift(dict(_stages())[name]) == []


@pytest.mark.parametrize("name", list(STAGES))
def test_stage_params_are_what_the_stage_reads(name):
    assert params_drift(dict(_stages())[name]) == []


def test_the_drift_checks_fail_when_a_dep_or_a_param_is_dropped():
    stage = dict(_stages())["cells"]
    dropped = dict(stage, deps=[d for d in stage["deps"] if d != "fogl/experiments/run.py"])
    assert "fogl/experiments/run.py is run but not a dep" in deps_drift(dropped)
    assert any("holds" in p for p in deps_drift(dict(stage, deps=stage["deps"] + ["fogl/data"])))
    dropped = dict(stage, params=[p for p in stage["params"] if p != "regressors"])
    assert any(p.startswith("reads regressors.") for p in params_drift(dropped))
    assert "lists r but reads nothing under it" in params_drift(
        dict(stage, params=stage["params"] + ["r"])
    )


def test_validate_checks_every_param_any_stage_reads():
    stages = dict(_stages())
    checked = params_read(stages["validate"])
    for name, stage in stages.items():
        assert params_read(stage) <= checked, name
        if name != "validate":  # so DVC runs it first and stops on a bad value
            assert "results/validated.txt" in stage["deps"], name


def test_validate_knows_what_generate_writes():
    validate = load_script("stages/validate.py")
    generated = [o for o in DVC["stages"]["generate"]["outs"] if isinstance(o, str)]
    assert sorted(validate.GENERATED) == sorted(generated)


def test_the_mechanism_reads_the_premise_studys_cells_back():
    """fogl_mechanism's cells at the default views are the premise study's judged FOGL cells:
    the same settings and folders key the cell cache, so the stage reads them back instead of
    running them again (and fails at once if its cells were not judged)."""
    from fogl.config import Params
    from fogl.studies.common import StudyContext

    premise = load_script("studies/stages/premise.py")
    job = load_script("studies/stages/fogl_mechanism.py").JOB
    assert job.judged and job.cache
    assert job.data.paths == premise.DATA
    p = Params.load(ROOT / "params.yaml")
    context = StudyContext(p, None, job.budget, job.seeds, job.judged, job.data.paths)
    views = context.settings().fogl.views
    assert context.settings({"fogl.views": views}) == premise.read_params(p)["settings"]
