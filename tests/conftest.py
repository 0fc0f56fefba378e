from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT.parent / "shared" / "fixtures"


@pytest.fixture(scope="session")
def fixtures() -> Path:
    """The real Cornell / Jacquard sample files beside the checkout (``../shared/fixtures``)."""
    assert FIXTURES.is_dir(), f"real-data fixtures not found at {FIXTURES}: tests need ../shared/fixtures beside the checkout"
    return FIXTURES
