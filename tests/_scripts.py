"""The repository's ``scripts/*.py`` imported as modules, for their tests (scripts run as files
share no package)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any


def script(name: str) -> Any:
    """``scripts/NAME.py`` imported as a module."""
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
