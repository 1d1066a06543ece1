"""The README's Python example runs as written."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text("utf-8"), flags=re.S)


def test_readme_python_example_runs() -> None:
    blocks = _blocks()
    assert blocks, "the README has a Python example"
    namespace: dict[str, object] = {}
    exec(compile(blocks[0], str(README), "exec"), namespace)
    det = namespace["det"]
    assert det.occluded  # type: ignore[attr-defined]


def test_readme_instance_masks_example_runs(capsys) -> None:  # type: ignore[no-untyped-def]
    (block,) = [b for b in _blocks() if "Pipeline(instances=True)" in b]
    namespace: dict[str, object] = {}
    exec(compile(block, str(README), "exec"), namespace)
    printed = capsys.readouterr().out.splitlines()
    assert printed, "some occluded person was printed"
    frames = [int(line.split()[0]) for line in printed]
    assert frames == sorted(frames) and all(0 <= f < 40 for f in frames)
