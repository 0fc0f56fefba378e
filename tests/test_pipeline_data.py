"""End-to-end: `dvc repro` of the data stages in a temporary copy of the repository."""

import csv
import json
import shutil

import numpy as np
import pytest
import yaml

from fogl.data.cornell import write_rectangles
from fogl.grasp import grasps_to_rectangles

from .e2e import make_repo_copy, run, tree_size_bytes

pytestmark = pytest.mark.slow


def test_data_stages_on_the_default_synthetic_benchmark(tmp_path):
    repo = make_repo_copy(tmp_path / "repo")
    run(["dvc", "repro", "partition", "data_report", "synthetic_report"], repo)
    raw = repo / "data" / "raw"
    size = tree_size_bytes(raw)
    # about 77 MB of Cornell-layout images, 94 MB of held-out views, 78 MB of Jacquard scenes
    assert size <= 280e6, f"synthetic data takes {size / 1e6:.1f} MB on disk"
    assert len(list((raw / "synthetic-cornell").glob("[0-9][0-9]/pcd*r.png"))) == 885
    # the server's Jacquard-like set: 10.7x the 168 "others" images, as in the paper (10.8k / 1008)
    assert len(list((raw / "synthetic-jacquard").glob("*/*_RGB.png"))) == 1800
    # 6 new views of each of the 184 robot-category instances; the server's "others" get none
    assert len(list((raw / "synthetic-cornell" / "heldout").glob("*/pcd*r.png"))) == 1104
    with (repo / "data" / "prepared" / "sweep" / "cornell-heldout" / "index.csv").open() as f:
        held = {row["category"] for row in csv.DictReader(f)}
    assert len(held) == 20 and not held & {"home_others", "office_others"}
    table = (repo / "reports" / "recategorisation.md").read_text()
    assert "885 images" in table and "(paper" not in table  # Table I counts reproduced
    assert (repo / "reports" / "figures" / "synthetic_contact_sheet.png").stat().st_size > 10_000
    shards_dir = repo / "data" / "shards"
    seeds = yaml.safe_load((repo / "params.yaml").read_text())["study_budget"]["seeds"]
    assert sorted(p.name for p in shards_dir.iterdir()) == [f"seed-{s}" for s in seeds]  # focus
    shards = json.loads((shards_dir / "seed-0" / "shards.json").read_text())
    assert len(shards["robots"]) == 20 and len(shards["auxiliary"]) == 168
    other = json.loads((shards_dir / "seed-1" / "shards.json").read_text())
    assert other["test"] != shards["test"] and len(other["test"]) == len(shards["test"])
    with (shards_dir / "seed-0" / "stats.csv").open() as f:
        stats = list(csv.DictReader(f))
    assert all(float(s["dominant_share"]) == 1.0 for s in stats)  # default r = 1.0


def _files(root) -> dict:
    return {f: f.read_bytes() for f in sorted(root.rglob("*")) if f.is_file()}


REAL_LAYOUT_NAMES = {"Mug": 10, "Razor": 10, "Scissors": 10, "Shoe": 10, "Stapler": 3}


def real_layout_folder(root, fixtures, names):
    """A Cornell-layout folder of real fixture images (reused under several ids) with hand-written
    rectangles."""
    folder = root / "01"
    folder.mkdir(parents=True)
    lines, image_id = [], 100
    rng = np.random.default_rng(0)
    for name, n in names.items():
        for _ in range(n):
            src = fixtures / "cornell" / "01" / f"pcd{100 + image_id % 2:04d}"
            for suffix in ("r.png", "d.tiff"):
                shutil.copy(f"{src}{suffix}", folder / f"pcd{image_id:04d}{suffix}")
            grasps = np.column_stack(
                [
                    rng.uniform(290, 350, 3),
                    rng.uniform(210, 270, 3),
                    rng.uniform(-1.5, 1.5, 3),
                    [40] * 3,
                    [20] * 3,
                ]
            )
            write_rectangles(folder / f"pcd{image_id:04d}cpos.txt", grasps_to_rectangles(grasps))
            lines.append(f"{image_id} {len(lines) // 4} {name} 0")
            image_id += 1
    (root / "z.txt").write_text("\n".join(lines) + "\n")
    return root


def test_data_stages_on_a_real_cornell_layout_folder(tmp_path, fixtures):
    real = real_layout_folder(tmp_path / "real-cornell", fixtures, REAL_LAYOUT_NAMES)
    override = {
        "r": 0.5,
        "data": {"cornell_dir": str(real), "jacquard_dir": str(fixtures / "jacquard")},
        "partition": {
            "n_robots": 4,
            "robot_categories": ["cup&bowl", "shaver", "scissors", "shoes"],
        },
    }
    repo = make_repo_copy(tmp_path / "repo", override)
    out = run(["dvc", "repro", "partition", "data_report"], repo)
    assert "generate" not in out.stdout  # the synthetic generator is not upstream of a real folder
    assert not (repo / "data" / "raw").exists()
    table = (repo / "reports" / "recategorisation.md").read_text()
    assert "cup&bowl 10 (paper 44)" in table and "others 3 (paper 133)" in table
    shards = json.loads((repo / "data" / "shards" / "seed-0" / "shards.json").read_text())
    assert len(shards["robots"]) == 4 and len(shards["auxiliary"]) == 3
    meta = json.loads((repo / "data" / "prepared" / "sweep" / "jacquard" / "meta.json").read_text())
    assert meta["images"] == 4  # the real Jacquard samples
    # the same params give the same bytes: prepare and partition run again
    first = {d: _files(repo / "data" / d) for d in ("prepared", "shards")}
    run(["dvc", "repro", "--force", "prepare", "partition", "--single-item"], repo)
    assert {d: _files(repo / "data" / d) for d in ("prepared", "shards")} == first


def test_unknown_object_name_fails_cleanly_without_outputs(tmp_path, fixtures):
    real = real_layout_folder(tmp_path / "real-cornell", fixtures, {"Mug": 4, "Teapot": 2})
    repo = make_repo_copy(
        tmp_path / "repo",
        {"data": {"cornell_dir": str(real), "jacquard_dir": str(fixtures / "jacquard")}},
    )
    (repo / "reports" / "recategorisation.md").unlink(missing_ok=True)
    proc = run(["python", "stages/prepare.py"], repo, check=False)
    assert proc.returncode == 2
    assert "error:" in proc.stderr and "'Teapot' (image 0104)" in proc.stderr
    assert not (repo / "data" / "prepared").exists()
    assert not (repo / "reports" / "recategorisation.md").exists()


def test_out_of_range_r_fails_cleanly(tmp_path, fixtures):
    real = real_layout_folder(tmp_path / "real-cornell", fixtures, REAL_LAYOUT_NAMES)
    override = {
        "r": 1.5,
        "data": {"cornell_dir": str(real), "jacquard_dir": str(fixtures / "jacquard")},
        "partition": {
            "n_robots": 4,
            "robot_categories": ["cup&bowl", "shaver", "scissors", "shoes"],
        },
    }
    repo = make_repo_copy(tmp_path / "repo", override)
    run(["python", "stages/prepare.py"], repo)
    proc = run(["python", "stages/partition.py"], repo, check=False)
    assert proc.returncode == 2 and "r = 1.5 must be <= 1.0" in proc.stderr
    assert not (repo / "data" / "shards").exists()
