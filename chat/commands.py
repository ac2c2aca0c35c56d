"""Slash commands: one registry that the conversation runs, /help lists and Tab completes.

A `Command` is a name, what it does (`run`) and, optionally, what its
argument may be (`complete`, for Tab). Who provides a command does not
matter: the conversation has /skip, /quit, /undo and /forget, the display
/help, /scene, /known and /why, the knowledge saver /save; a new front end
brings its own. Their wording (usage and one line of help) is data, in
chat/data/commands.toml, in /help order; a command without wording there is a
packaging bug and is refused.

`run(conversation, argument)` returns the outcome that resolves the pending
question ("skipped", "quit", "withdrawn"), or None when the question still
stands (/help, /known, a /forget that changed nothing).
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from curiobot.chat.conversation import Conversation

Run = Callable[["Conversation", str], "str | None"]
Complete = Callable[["Conversation"], Iterable[str]]


@dataclass(frozen=True, slots=True)
class Wording:
    """How /help shows a command."""

    name: str
    usage: str
    text: str
    #: False hides the command in --study sessions (it would show scores).
    study: bool = True


@cache
def wordings() -> tuple[Wording, ...]:
    """Every command's wording, in /help order (commands.toml)."""
    doc: dict[str, Any] = tomllib.loads(
        files("curiobot.chat").joinpath("data/commands.toml").read_text("utf-8")
    )
    return tuple(Wording(**c) for c in doc["commands"])


@dataclass(frozen=True, slots=True)
class Command:
    """One slash command: what it does and what its argument may be."""

    name: str
    run: Run
    complete: Complete | None = None

    @property
    def wording(self) -> Wording:
        for w in wordings():
            if w.name == self.name:
                return w
        raise LookupError(f"commands.toml has no wording for the command /{self.name}")


class Commands:
    """The registry of one conversation: every command, by name, in /help order."""

    def __init__(self, commands: Iterable[Command] = ()) -> None:
        self._by_name: dict[str, Command] = {}
        for command in commands:
            self.add(command)

    def add(self, command: Command) -> None:
        if command.name in self._by_name:
            raise ValueError(f"two commands are named /{command.name}")
        command.wording  # noqa: B018 - refuses a command /help could not list
        self._by_name[command.name] = command

    def get(self, name: str) -> Command | None:
        return self._by_name.get(name)

    def listed(self, *, study: bool = False) -> tuple[Command, ...]:
        """The commands in /help order; --study leaves out those that show scores."""
        return tuple(
            self._by_name[w.name]
            for w in wordings()
            if w.name in self._by_name and (w.study or not study)
        )

    def names(self, *, study: bool = False) -> tuple[str, ...]:
        return tuple(c.name for c in self.listed(study=study))

    def arguments(self, name: str, conversation: Conversation) -> Sequence[str]:
        """What Tab may offer after "/name ": nothing for a command without an argument."""
        command = self.get(name)
        if command is None or command.complete is None:
            return ()
        return tuple(command.complete(conversation))
