"""Shared fixtures: where the real data lives, and seeded generators."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from _data import MPEG7, ROOT


@pytest.fixture(scope="session")
def mpeg7() -> Path:
    """The MPEG-7 CE-Shape-1 folder; tests that need it are skipped when it is absent."""
    if MPEG7 is None:
        pytest.skip(f"MPEG-7 data not found at {ROOT / 'mpeg7'} (set RECONTOUR_DATA)")
    return MPEG7


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20121)
