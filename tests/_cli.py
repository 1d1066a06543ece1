"""``recontour evaluate`` command lines parsed as the command parses them, for the tests of the
benchmarks' option handling (``evaluation.run(evaluate_args([...]))``)."""

from __future__ import annotations

import argparse

from recontour import evaluation


def evaluate_args(argv: list[str]) -> argparse.Namespace:
    """The parsed arguments of ``recontour`` + ``argv`` (``["evaluate", ...]``)."""
    parser = argparse.ArgumentParser(prog="recontour")
    evaluation.register(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(argv)
