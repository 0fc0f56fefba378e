import fcntl
import os
import shutil
from pathlib import Path

import pytest

from .e2e import DEPLOY_GROUP, TINY_PIPELINE_GROUP

# Work units (pytest-xdist groups) that take minutes, longest first: the two workers of
# `make test` start on them (each keeps one more unit queued before it runs its first).
LONG_GROUPS = (TINY_PIPELINE_GROUP, DEPLOY_GROUP)

ROOT = Path(__file__).resolve().parents[1]
# Folder of the real Cornell / Jacquard sample files; a relative value is taken from the
# repository root, so the default is ``../shared/fixtures`` beside the checkout.
FIXTURES_VARIABLE = "FOGL_FIXTURES"
FIXTURES_DEFAULT = "../shared/fixtures"
# Set to 1 where the samples must be there (CI): their absence fails the tests instead of skipping.
REQUIRE_VARIABLE = "FOGL_REQUIRE_FIXTURES"


def fixtures_dir() -> Path:
    """The real-samples folder named by ``FOGL_FIXTURES`` (default ``../shared/fixtures``)."""
    path = Path(os.environ.get(FIXTURES_VARIABLE) or FIXTURES_DEFAULT).expanduser()
    return Path(os.path.normpath(path if path.is_absolute() else ROOT / path))


@pytest.fixture(scope="session")
def fixtures() -> Path:
    """The real Cornell / Jacquard sample files (``cornell/01``, ``cornell-nan``, ``jacquard``).

    Where the folder is absent, a test that needs it is skipped with a reason saying where to put
    the samples, or fails with the same message when ``FOGL_REQUIRE_FIXTURES=1``.
    """
    path = fixtures_dir()
    if not path.is_dir():
        message = (
            f"real Cornell/Jacquard samples not found at {path}: "
            f"put them there or set {FIXTURES_VARIABLE}"
        )
        if os.environ.get(REQUIRE_VARIABLE) == "1":
            pytest.fail(f"{message} ({REQUIRE_VARIABLE}=1 requires them)", pytrace=False)
        pytest.skip(message)
    return path


@pytest.fixture(scope="session")
def tiny_pipeline_repo(tmp_path_factory, worker_id) -> Path:
    """The repository after a whole tiny ``dvc repro`` (:data:`tests.e2e.TINY_PIPELINE`), built
    once for the whole run: the first pytest-xdist worker to need it builds it while the others
    wait on a lock. A test that changes it works on :func:`tests.e2e.copy_built_repo` of it."""
    from .e2e import built_tiny_pipeline

    base = tmp_path_factory.getbasetemp()
    root = (base if worker_id == "master" else base.parent) / "tiny-pipeline"
    root.mkdir(exist_ok=True)
    with (root / "lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if not (root / "built").exists():
            shutil.rmtree(root / "repo", ignore_errors=True)  # a build that failed
            built_tiny_pipeline(root / "repo")
            (root / "built").touch()
    return root / "repo"


def pytest_collection_modifyitems(items):
    """The order the two workers of `make test` take work in: the tiny pipeline's fault tests
    first (the worker that takes them builds the tiny pipeline, about ten minutes), beside the
    deployment tests; then the other slow tests, then the rest; last the other tests of the
    built tiny pipeline, so that they start after it is built instead of waiting for it."""

    def rank(item) -> int:
        group = item.get_closest_marker("xdist_group")
        name = None if group is None else group.kwargs.get("name", group.args[0])
        if name in LONG_GROUPS:
            return LONG_GROUPS.index(name)
        if "tiny_pipeline_repo" in item.fixturenames:
            return len(LONG_GROUPS) + 2
        return len(LONG_GROUPS) + (item.get_closest_marker("slow") is None)

    items.sort(key=rank)  # stable
