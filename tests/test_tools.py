"""The repository tools: README include blocks, pipeline timing, table comparison."""

import pytest

from tools.readme_results import render


def test_include_blocks_take_the_file_without_its_heading(tmp_path):
    (tmp_path / "t.md").write_text("# Table II\n\n| a |\n|---|\n| 1.00 |\n## Part\n")
    readme = "intro\n<!-- include: t.md -->\nstale\n<!-- /include -->\nafter\n"
    assert render(readme, tmp_path) == (
        "intro\n<!-- include: t.md -->\n| a |\n|---|\n| 1.00 |\n#### Part\n"
        "<!-- /include -->\nafter\n"
    )
    assert render(render(readme, tmp_path), tmp_path) == render(readme, tmp_path)


def test_include_links_resolve_from_the_including_document(tmp_path):
    (tmp_path / "reports").mkdir()
    (tmp_path / "reports" / "b.md").write_text(
        "# B\n\n![plot](figures/p.png) [web](https://x.org/a.png) [here](#b)  \n"
    )
    doc = "<!-- include: reports/b.md -->\n<!-- /include -->\n"
    assert "](reports/figures/p.png)" in render(doc, tmp_path)
    rendered = render(doc, tmp_path, at="docs")
    assert "![plot](../reports/figures/p.png) [web](https://x.org/a.png) [here](#b)" in rendered
    assert "[here](#b)\n" in rendered  # trailing spaces dropped
    assert render(rendered, tmp_path, at="docs") == rendered


def test_every_document_is_refreshed(tmp_path):
    from tools.readme_results import documents

    (tmp_path / "docs").mkdir()
    for name in ("README.md", "docs/b.md", "docs/a.md", "docs/notes.txt"):
        (tmp_path / name).write_text("x\n")
    assert [p.relative_to(tmp_path).as_posix() for p in documents(tmp_path)] == [
        "README.md",
        "docs/a.md",
        "docs/b.md",
    ]


def test_a_missing_include_names_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="reports/none.md"):
        render("<!-- include: reports/none.md -->\n<!-- /include -->\n", tmp_path)


def test_stage_times_come_from_the_running_stage_lines():
    import sys

    from tools.time_pipeline import report, timed

    script = (
        "import time; print(\"Running stage 'a':\", flush=True); time.sleep(0.3); "
        "print(\"Running stage 'b':\", flush=True)"
    )
    rc, total, stages = timed([sys.executable, "-c", script])
    assert rc == 0 and [name for name, _ in stages] == ["a", "b"]
    # stage times partition the time after the first stage line: never more than the total
    assert stages[0][1] >= 0.3 and sum(s for _, s in stages) <= total
    text = report(["dvc", "repro"], rc, total, stages)
    assert "| `a` |" in text and "exit status 0" in text
    # the machine and both budgets' seeds, as params.yaml held them
    assert "cores" in text and "study budget:" in text and "sweep budget:" in text
    assert "seeds [" in text


def test_table_comparison_known_answer():
    from tools.precision_check import accuracy_cells, compare, difference_error

    before = accuracy_cells("algorithm,IID,r=1.0\nOracle,90.00,-\nFedAvg,40.00,50.00\n")
    after = accuracy_cells("algorithm,IID,r=1.0\nOracle,88.00,-\nFedAvg,47.00,49.00\n")
    assert before == {("Oracle", "IID"): 90.0, ("FedAvg", "IID"): 40.0, ("FedAvg", "r=1.0"): 50.0}
    c = compare(before, after, tolerance=5.0)
    assert (
        c["cells"] == 3
        and c["within"] == 2
        and c["worst"] == ("FedAvg", "IID")
        and c["worst_diff"] == 7.0
    )
    assert c["mean_abs"] == pytest.approx(10 / 3) and c["mean"] == pytest.approx(4 / 3)
    assert difference_error(100) == pytest.approx(100 * (0.5 / 100) ** 0.5)
    with pytest.raises(SystemExit, match="different cells"):
        compare(before, {("Oracle", "IID"): 1.0}, 5.0)


def test_transfer_summary_separates_the_diagonal():
    import numpy as np

    from tools.transfer_check import summary

    m = np.array([[80.0, 10.0, np.nan], [20.0, 60.0, 30.0], [0.0, 40.0, 70.0]])
    assert summary(m) == pytest.approx((70.0, 20.0))


def test_precision_check_reads_both_table_layouts():
    from tools.precision_check import accuracy_cells

    wide = "algorithm,IID,r=1.0\nFedAvg,50.00,-\n"
    long = "algorithm,column,mean,ci95,n_seeds\nFedAvg,IID,50.00,1.20,3\nFedAvg,r=1.0,-,,0\n"
    assert accuracy_cells(wide) == accuracy_cells(long) == {("FedAvg", "IID"): 50.0}


def test_the_paper_profile_validates_and_becomes_one_dvc_exp_run(tmp_path):
    from tools.run_profile import ROOT, profile_command

    cmd = profile_command(ROOT / "profiles" / "paper.yaml", ROOT / "params.yaml", ["--queue"])
    assert cmd[:5] == ["dvc", "exp", "run", "-n", "profile-paper"] and cmd[-1] == "--queue"
    sets = dict(a.split("=", 1) for a in cmd[6:-1:2])
    # both budgets at the paper's 50 x 5 at 224 px
    for budget in ("study_budget", "sweep_budget"):
        assert sets[f"{budget}.rounds"] == "50" and sets[f"{budget}.local_epochs"] == "5"
        assert sets[f"{budget}.size_px"] == "224"
    assert sets["generate.jacquard_size_px"] == "1024" and sets["model.dropout"] == "0.1"


def test_a_profile_key_params_yaml_lacks_or_a_bad_value_is_named(tmp_path):
    from fogl.errors import ConfigError
    from tools.run_profile import ROOT, profile_command

    typo = tmp_path / "typo.yaml"
    typo.write_text("train:\n  roundz: 3\n")
    with pytest.raises(ConfigError, match="train.roundz is not a key"):
        profile_command(typo, ROOT / "params.yaml", [])
    bad = tmp_path / "bad.yaml"
    bad.write_text("study_budget:\n  rounds: 0\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: study_budget.rounds = 0 must be >= 2"):
        profile_command(bad, ROOT / "params.yaml", [])


def test_precision_check_reads_both_claims_layouts():
    from tools.precision_check import claim_verdicts

    earlier = [
        {"claim": "Table II: a", "holds_in_ours": True, "aa_check": False},
        {"claim": "Table III: b", "holds_in_ours": False, "aa_check": False},
        {"claim": "A/A", "holds_in_ours": False, "aa_check": True},
    ]
    current = [
        {"id": "II.falls", "claim": "Table II: a", "verdict": "inconclusive", "aa_check": False},
        {"id": "AA.IID", "claim": "A/A", "verdict": "inconclusive", "aa_check": True},
    ]
    assert claim_verdicts(earlier) == {"Table II: a": "holds", "Table III: b": "not"}
    assert claim_verdicts(current) == {"II.falls": "inconclusive"}  # matched by id, A/A left out


def test_sweep_cost_adds_each_table_stages_cells_and_its_pretraining_once_per_worker():
    from fogl.experiments.paper import sweep_groups
    from tools.sweep_cost import kind, sweep_kinds, table_seconds

    timed = {k: max(cs, key=lambda c: c.r) for k, cs in sweep_kinds().items()}
    seconds = {s.label: 1.0 for s in timed.values()}  # every cell one second
    pretraining = {s.label: (10.0 if s.init != "scratch" else None) for s in timed.values()}
    per_table = table_seconds(seconds, pretraining, workers=2)
    groups = sweep_groups((0,))
    assert set(per_table) == set(groups)
    for group, cells in groups.items():
        inits = {c.init for c in cells if c.init != "scratch"}  # each pretrained once per worker
        assert per_table[group] == len(cells) + 2 * 10.0 * len(inits), group
    assert sum(len(c) for c in groups.values()) == sum(len(v) for v in sweep_kinds().values())
    assert all(kind(c) in timed for cs in groups.values() for c in cs)


def test_study_cost_counts_each_kind_of_the_premise_studys_cells():
    from collections import Counter

    from fogl.studies.premise import seed_cells
    from tools.study_cost import kind

    assert Counter(kind(spec) for spec in seed_cells(3)) == {
        "FedAvg": 5,
        "FOGL-FedAvg": 5,
        "Oracle": 1,
        "A/A replica": 2,
    }
