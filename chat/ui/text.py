"""The chat interface's own wording (help, tables, notices), from chat/data/chat_ui.toml.

The robot's conversational lines live in phrases.toml (the loop's); these are
the lines of the terminal front end around it, kept as data for the same
reason: wording is changed without touching code.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import Any


@dataclass(frozen=True, slots=True)
class Command:
    """One slash command as /help lists it."""

    name: str
    usage: str
    text: str
    #: False hides the command in --study sessions (it would show scores).
    study: bool = True


@cache
def _data() -> dict[str, Any]:
    text = files("curiobot.chat").joinpath("data/chat_ui.toml").read_text("utf-8")
    return tomllib.loads(text)


def line(key: str, **fields: Any) -> str:
    """One interface line with its fields filled in."""
    return str(_data()["lines"][key]).format(**fields)


def commands(*, study: bool = False) -> tuple[Command, ...]:
    """The slash commands, in /help order; --study leaves out those that show scores."""
    out = tuple(Command(**c) for c in _data()["commands"])
    return tuple(c for c in out if c.study or not study)
