"""The study kit's wording, from chat/data/study.toml (wording is data, not code)."""

from __future__ import annotations

import tomllib
from functools import cache
from importlib.resources import files
from typing import Any


@cache
def _data() -> dict[str, Any]:
    text = files("curiobot.chat").joinpath("data/study.toml").read_text("utf-8")
    return tomllib.loads(text)


def line(key: str, **fields: Any) -> str:
    """One line of the study kit with its fields filled in."""
    return str(_data()["lines"][key]).format(**fields)
