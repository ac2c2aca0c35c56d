"""Argument types the subcommands share: one-line errors, never a traceback."""

from __future__ import annotations

import argparse


def seed(text: str) -> int:
    """argparse type of a --seed: a whole number from 0 up (numpy's generators refuse less)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"a seed must not be negative, got {n}")
    return n
