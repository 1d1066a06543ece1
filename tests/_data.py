"""Where the real data lives for the tests: ``../shared/data`` beside the project, or the folder
``$RECONTOUR_DATA`` names (the same layout: ``mpeg7/``, ``pennfudan/``, ``gait/``, ``video/``).
Tests that need a set are skipped, with the reason, when it is absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(
    os.environ.get("RECONTOUR_DATA", Path(__file__).resolve().parents[1].parent / "shared" / "data")
)


def dataset(name: str) -> Path | None:
    """``ROOT / name`` if that folder exists, else None."""
    path = ROOT / name
    return path if path.is_dir() else None


MPEG7 = dataset("mpeg7")

#: Marks a test that needs the MPEG-7 shapes.
needs_mpeg7 = pytest.mark.skipif(
    MPEG7 is None, reason=f"MPEG-7 data not found at {ROOT / 'mpeg7'} (set RECONTOUR_DATA)"
)
