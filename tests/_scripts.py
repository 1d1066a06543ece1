"""The repository's ``scripts/*.py`` imported as modules, for their tests (scripts run as files
share no package)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any


def script(name: str) -> Any:
    """``scripts/NAME.py`` imported as a module (``scripts.NAME`` in ``sys.modules``, as a
    dataclass defined in it needs its module there)."""
    key = f"scripts.{name}"
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(key, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[key] = module
    spec.loader.exec_module(module)
    return module
