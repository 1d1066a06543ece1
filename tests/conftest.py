"""Shared fixtures: where the real data lives, and seeded generators."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

#: ``../shared/data`` beside the project, or ``$RECONTOUR_DATA``.
DATA = Path(
    os.environ.get("RECONTOUR_DATA", Path(__file__).resolve().parents[1].parent / "shared" / "data")
)


@pytest.fixture(scope="session")
def mpeg7() -> Path:
    """The MPEG-7 CE-Shape-1 folder; tests that need it are skipped when it is absent."""
    path = DATA / "mpeg7"
    if not path.is_dir():
        pytest.skip(f"MPEG-7 data not found at {path} (set RECONTOUR_DATA)")
    return path


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20121)
