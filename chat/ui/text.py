"""The chat interface's own wording (tables, notices), from chat/data/chat_ui.toml.

The robot's conversational lines live in phrases.toml (the loop's), the slash
commands' wording in commands.toml (the registry's); these are
the lines of the terminal front end around it, kept as data for the same
reason: wording is changed without touching code.
"""

from __future__ import annotations

import tomllib
from functools import cache
from importlib.resources import files
from typing import Any


@cache
def _data() -> dict[str, Any]:
    text = files("curiobot.chat").joinpath("data/chat_ui.toml").read_text("utf-8")
    return tomllib.loads(text)


def line(key: str, **fields: Any) -> str:
    """One interface line with its fields filled in."""
    return str(_data()["lines"][key]).format(**fields)
