"""Argument types the subcommands share: one-line errors, never a traceback."""

from __future__ import annotations

import argparse
from dataclasses import fields
from typing import Any, TypeVar

T = TypeVar("T")


def options_of(cls: type[T], args: argparse.Namespace, **given: Any) -> T:
    """A frozen options dataclass (ChatOptions, BatchConfig) from the parsed arguments
    of the same names; `given` sets the fields whose argument is spelled otherwise."""
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    taken = {n: getattr(args, n) for n in names if n not in given and hasattr(args, n)}
    return cls(**taken, **given)


def _whole(text: str, expected: str, negative: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(negative.format(n=n))
    return n


def seed(text: str) -> int:
    """argparse type of a --seed: a whole number from 0 up (numpy's generators refuse less)."""
    return _whole(text, "a whole number", "a seed must not be negative, got {n}")


def count(text: str) -> int:
    """argparse type of a count (--initial, --seed of batch): an integer from 0 up."""
    return _whole(text, "an integer", "expected a non-negative integer, got {n}")


def features(text: str) -> tuple[str, ...]:
    """argparse type of --features: names such as "color,shape,size", each once."""
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.features import FEATURES, features_named

    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    try:
        features_named(names)
    except KnowledgeError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return tuple(name for name in FEATURES if name in names)
