"""The sweep's worker pool: every result comes back, a worker's error is re-raised in the
parent as itself (with the worker's traceback as its cause), and so is an initializer's."""

import pytest

from fogl.data.prepared import write_prepared
from fogl.errors import ConfigError
from fogl.experiments.pool import STUDY, WorkerPool, run_study

from .tiny import tiny_prepared


def square(x: int) -> int:
    if x == 3:
        raise ValueError("three")
    return x * x


def bad_initializer() -> None:
    raise ConfigError("the workers' settings are bad")


def test_results_come_back_from_every_worker():
    with WorkerPool(2) as pool:
        assert sorted(pool.imap_unordered(square, [0, 1, 2, 4, 5])) == [0, 1, 4, 16, 25]
        assert len(set(pool.pids)) == 2


def test_a_workers_error_is_raised_in_the_parent():
    with pytest.raises(ValueError, match="three") as err:
        with WorkerPool(2) as pool:
            list(pool.imap_unordered(square, range(6)))
    assert "in the worker" in str(err.value.__cause__) and "square" in str(err.value.__cause__)


def test_an_initializers_error_is_raised_in_the_parent():
    with pytest.raises(ConfigError, match="settings are bad"):
        with WorkerPool(2, bad_initializer) as pool:
            list(pool.imap_unordered(square, range(4)))


def prepared_images(task: int) -> tuple[int, tuple]:
    data = STUDY["data"]
    return task, (STUDY["params"], len(data.cornell.rgb), data.jacquard is None)


def test_a_study_runs_on_workers_holding_the_repositorys_data(tmp_path):
    p = tiny_prepared()
    out = tmp_path / "data" / "prepared" / "study" / "cornell"
    write_prepared(out, list(p.rgb), list(p.depth), list(p.rectangles), p.index, p.meta)
    results, minutes = run_study(prepared_images, [0, 1, 2], 2, "study", tmp_path, "study")
    # no Jacquard set prepared: the workers hold the Cornell images alone
    expected = (str(tmp_path / "params.yaml"), len(p.rgb), True)
    assert results == {k: expected for k in range(3)} and minutes >= 0
