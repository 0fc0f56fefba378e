import os

import pytest

from fogl.errors import DataError
from fogl.io import atomic_dir, atomic_file, read_json, write_json


def test_atomic_dir_replaces_only_on_success(tmp_path):
    out = tmp_path / "out"
    with atomic_dir(out) as tmp:
        (tmp / "a.txt").write_text("1")
    assert (out / "a.txt").read_text() == "1"
    with pytest.raises(RuntimeError):
        with atomic_dir(out) as tmp:
            (tmp / "a.txt").write_text("2")
            raise RuntimeError("stage failed half way")
    assert (out / "a.txt").read_text() == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary left behind
    assert oct(out.stat().st_mode & 0o777) != oct(0o700)


def test_atomic_file_and_json(tmp_path):
    f = tmp_path / "x.json"
    write_json(f, {"b": 1, "a": [1, 2]})
    assert f.read_text().startswith('{\n "a"')
    assert read_json(f) == {"a": [1, 2], "b": 1}
    with pytest.raises(ValueError):
        with atomic_file(f) as h:
            h.write("partial")
            raise ValueError
    assert read_json(f) == {"a": [1, 2], "b": 1}
    assert os.stat(f).st_mode & 0o044  # readable by others, as files normally are
    f.write_text("{broken")
    with pytest.raises(DataError, match=r"x.json: not valid JSON"):
        read_json(f)
