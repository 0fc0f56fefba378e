"""The README refresher copies generated Markdown into its include blocks."""

import pytest

from tools.readme_results import render


def test_include_blocks_take_the_file_without_its_heading(tmp_path):
    (tmp_path / "t.md").write_text("# Table II\n\n| a |\n|---|\n| 1.00 |\n## Part\n")
    readme = "intro\n<!-- include: t.md -->\nstale\n<!-- /include -->\nafter\n"
    assert render(readme, tmp_path) == "intro\n<!-- include: t.md -->\n| a |\n|---|\n| 1.00 |\n#### Part\n<!-- /include -->\nafter\n"
    assert render(render(readme, tmp_path), tmp_path) == render(readme, tmp_path)


def test_a_missing_include_names_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="reports/none.md"):
        render("<!-- include: reports/none.md -->\n<!-- /include -->\n", tmp_path)


def test_stage_times_come_from_the_running_stage_lines():
    import sys

    from tools.time_pipeline import report, timed

    script = "import time; print(\"Running stage 'a':\", flush=True); time.sleep(0.3); print(\"Running stage 'b':\", flush=True)"
    rc, total, stages = timed([sys.executable, "-c", script])
    assert rc == 0 and [name for name, _ in stages] == ["a", "b"]
    assert stages[0][1] >= 0.3 and abs(sum(s for _, s in stages) - total) < 0.5
    text = report(["dvc", "repro"], rc, total, stages)
    assert "| `a` |" in text and "exit status 0" in text
