"""The sweep's worker pool: every result comes back, a worker's error is re-raised in the
parent as itself (with the worker's traceback as its cause), and so is an initializer's."""

import pytest

from fogl.errors import ConfigError
from fogl.experiments.pool import WorkerPool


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
