import os
from pathlib import Path

import pytest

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
