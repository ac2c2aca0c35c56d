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


def figure_formats(text: str) -> tuple[str, ...]:
    """argparse type of --format: "png,pdf,svg", each a format matplotlib writes."""
    from curiobot.chat.batch.plots import parse_formats

    try:
        return parse_formats(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def dpi(text: str) -> float:
    """argparse type of --dpi: dots per inch, from 10 to 2400."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected dots per inch, got {text!r}") from None
    if not 10 <= value <= 2400:
        raise argparse.ArgumentTypeError(f"--dpi must be between 10 and 2400, got {text}")
    return value


def add_figure_options(p: argparse.ArgumentParser) -> None:
    """--format and --dpi, shared by `batch` and `report`."""
    p.add_argument(
        "--format", type=figure_formats, default=("png",), metavar="LIST",
        help="figure formats, comma-separated: png, pdf, svg (default png)",
    )  # fmt: skip
    p.add_argument("--dpi", type=dpi, default=100.0, metavar="N",
                   help="resolution of PNG figures, dots per inch (default 100)")  # fmt: skip
