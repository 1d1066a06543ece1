"""The ``recontour`` command.

Each subcommand lives in the module that implements it, which provides ``register(subparsers)``
(adds its parser and sets ``func``) ; ``func(args) -> int`` returns the exit code. A user's mistake
(a missing file, a bad option) is reported in one line on stderr with exit code 2, never as a
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["UserError", "main", "models_option"]

#: Modules that contribute subcommands, in the order they appear in ``--help``.
_COMMAND_MODULES = (
    "recontour.demo",
    "recontour.evaluation",
    "recontour.compare",
    "recontour.pipeline",
    "recontour.recover",
    "recontour.models",
)


class UserError(Exception):
    """A mistake in how the command was called: printed as one line, exit code 2."""


#: The model sets ``--models`` takes by name (anything else is a models file): the six
#: viewpoint averages the tracker uses by default, and the shipped pose models.
MODEL_SETS = ("pedestrian", "poses")


def models_option(value: str | Path | None) -> tuple[Any, ...] | None:
    """The pedestrian models of a ``--models`` option (None when it was not given): a set of
    :data:`MODEL_SETS` by name (``pedestrian``: :func:`recontour.pedestrian_models`, ``poses``:
    :func:`recontour.models.pose_models`), else a models file; a file that cannot be read or
    holds no models is reported as a :class:`UserError`."""
    if value is None:
        return None
    from recontour.models import load_models, pedestrian_models, pose_models

    named = dict(zip(MODEL_SETS, (pedestrian_models, pose_models), strict=True))
    if str(value) in named:
        return named[str(value)]()
    try:
        return load_models(Path(value))
    except (FileNotFoundError, ValueError) as exc:
        raise UserError(str(exc)) from None


def build_parser() -> argparse.ArgumentParser:
    from recontour import __version__

    parser = argparse.ArgumentParser(
        prog="recontour",
        description="Find where a contour is occluded and recover the hidden part.",
    )
    parser.add_argument("--version", action="version", version=f"recontour {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a command still being written is simply absent
            if exc.name != name:
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except UserError as exc:
        print(f"recontour {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"recontour {args.command}: interrupted", file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
