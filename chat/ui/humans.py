"""The terminal's humans: a person at the keyboard, and a pipe of lines.

Both are `Human`s of the one conversation (chat.conversation): they
`observe` what the robot says and `act` with a reply, or None when they have
gone. They print nothing of the robot's: the display observer does that.
(The simulated human is chat.sim's.)

Replies are cleaned the same way whatever the source (`clean_reply`): escape
sequences and control characters go, so that what reaches the parser and the
log is plain text. A reply longer than MAX_REPLY_CHARS is refused with a
notice, as no answer to "What is the color of ...?" is that long, and parsing
megabytes of paste would stall the session.

The piped human reads bytes and decodes them leniently (invalid UTF-8 becomes
U+FFFD), and never holds more than one bounded line in memory. It does not
use prompt_toolkit, which writes cursor-control codes even when stdin is not a
terminal.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from curiobot.chat.interrupts import Interrupted, from_outside
from curiobot.chat.messages import Reply, RobotLine
from curiobot.chat.persistence import state_dir
from curiobot.nlu import MAX_REPLY_CHARS

if TYPE_CHECKING:
    from prompt_toolkit import PromptSession
    from prompt_toolkit.completion import CompleteEvent, Completion
    from prompt_toolkit.document import Document

#: Bytes read at a time while skipping the rest of an over-long line.
_CHUNK = 1 << 16

# CSI and OSC escape sequences, then any other C0/C1 control character or DEL.
_ESCAPES = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b.?")
_CONTROLS = re.compile(r"[\x00-\x1f\x7f-\x9f]")

Notice = Callable[[str], None]


def clean_reply(text: str) -> str:
    """Plain text of a reply: no escape sequences or control characters, single spaces."""
    text = _ESCAPES.sub("", text)
    text = _CONTROLS.sub(" ", text)
    return " ".join(text.split())


def _too_long(notice: Notice | None, size: int) -> None:
    from curiobot.chat.ui import text as ui_text

    if notice is not None:
        notice(ui_text.line("reply_too_long", size=f"{size:,}", limit=f"{MAX_REPLY_CHARS:,}"))


class PipedHuman:
    """Replies read one per line from a byte stream (stdin when it is not a terminal)."""

    def __init__(self, stream: IO[bytes], *, notice: Notice | None = None) -> None:
        self._stream = stream
        self._notice = notice

    def observe(self, line: RobotLine) -> None:
        pass  # the display shows the robot's lines

    def act(self) -> Reply | None:
        while True:
            raw = self._stream.readline(MAX_REPLY_CHARS * 4 + 1)
            if not raw:
                return None
            if not raw.endswith(b"\n") and len(raw) > MAX_REPLY_CHARS * 4:
                _too_long(self._notice, len(raw) + self._skip_line())
                continue
            text = clean_reply(raw.decode("utf-8", errors="replace"))
            if len(text) > MAX_REPLY_CHARS:
                _too_long(self._notice, len(text))
                continue
            return Reply(text)

    def _skip_line(self) -> int:
        """Discard the rest of an over-long line; how many bytes it had."""
        skipped = 0
        while True:
            chunk = self._stream.readline(_CHUNK)
            skipped += len(chunk)
            if not chunk or chunk.endswith(b"\n"):
                return skipped


# --------------------------------------------------------------------------- keyboard


def history_path() -> Path | None:
    """The input history file, or None when no state directory can be made."""
    directory = state_dir()
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    path = directory / "history"
    if path.exists() and not os.access(path, os.R_OK | os.W_OK):
        return None
    return path


class ReplyCompleter:
    """Tab completion: slash commands, then labels the robot knows, then the vocabulary.

    A completion replaces the word being typed (or, for a label of several
    words, as many of the last words as it continues), so "it's a pi<Tab>"
    gives "it's a pink". After "/name " a command's own arguments are offered
    (`arguments`, from the command registry: /forget offers only the labels it
    takes), and nothing for a command without one.
    """

    def __init__(
        self,
        commands: Iterable[str],
        known: Callable[[], Iterable[str]],
        vocabulary: Callable[[], Iterable[str]] = tuple,
        arguments: Callable[[str], Iterable[str]] = lambda name: (),
    ) -> None:
        self._commands = tuple(f"/{c}" for c in commands)
        self._known = known
        self._vocabulary = vocabulary
        self._arguments = arguments

    def candidates(self, text: str) -> list[tuple[str, int]]:
        """(completion, how many characters before the cursor it replaces)."""
        if text.startswith("/") and " " not in text:
            return [(c, len(text)) for c in self._commands if c.startswith(text.lower())]
        if text.startswith("/"):
            name, _, argument = text[1:].partition(" ")
            return self._labels(argument, self._arguments(name.lower()))
        return self._labels(text, [*self._known(), *self._vocabulary()])

    @staticmethod
    def _labels(text: str, labels: Iterable[str]) -> list[tuple[str, int]]:
        lowered = text.lower()
        if not lowered or lowered[-1].isspace():
            return []
        # Word-aligned tails of the text: "a pi" -> "a pi", "pi".
        starts = [0] + [i + 1 for i, ch in enumerate(lowered) if ch.isspace()]
        tails = [lowered[s:] for s in starts]
        seen: set[str] = set()
        out: list[tuple[str, int]] = []
        for label in labels:
            if label in seen:
                continue
            for tail in tails:
                if label.startswith(tail) and label != tail:
                    out.append((label, len(tail)))
                    seen.add(label)
                    break
        return out


def _prompt_completer(completer: ReplyCompleter) -> object:
    """Wrap ReplyCompleter for prompt_toolkit (imported late, with prompt_toolkit)."""
    from prompt_toolkit.completion import Completer, Completion

    class _Completer(Completer):
        def get_completions(
            self, document: Document, complete_event: CompleteEvent
        ) -> Iterable[Completion]:
            for text, replaced in completer.candidates(document.text_before_cursor):
                yield Completion(text, start_position=-replaced)

    return _Completer()


def _signal_bindings() -> object:
    """prompt_toolkit turns a SIGINT at the prompt into a key, as it does Ctrl-C typed
    there; this one raises `Interrupted`, so that the signal ends the session as a
    signal (exit 130) while the key ends it as /quit does (exit 0)."""
    from prompt_toolkit.key_binding import KeyBindings

    bindings = KeyBindings()

    @bindings.add("<sigint>")
    def _signal(event: Any) -> None:
        event.app.exit(exception=Interrupted(), style="class:aborting")

    return bindings


class KeyboardHuman:
    """A person typing at a terminal, with prompt_toolkit's line editing.

    Tab completes commands and labels, Up/Down walk a history kept in a file
    (see `history_path`), and Ctrl-C or Ctrl-D end the session like /quit.
    """

    def __init__(
        self,
        completer: ReplyCompleter,
        *,
        notice: Notice | None = None,
        history: Path | None = None,
        session: PromptSession[str] | None = None,
    ) -> None:
        self._notice = notice
        if session is None:
            from prompt_toolkit import PromptSession
            from prompt_toolkit.history import FileHistory, InMemoryHistory

            session = PromptSession(
                history=FileHistory(str(history)) if history is not None else InMemoryHistory(),
                completer=_prompt_completer(completer),  # type: ignore[arg-type]
                complete_while_typing=False,
                enable_suspend=False,
                key_bindings=_signal_bindings(),
            )
        self._session = session

    def observe(self, line: RobotLine) -> None:
        pass  # the display shows the robot's lines

    def act(self) -> Reply | None:
        from prompt_toolkit.formatted_text import HTML

        while True:
            try:
                text = self._session.prompt(HTML("<b><ansigreen>you ›</ansigreen></b> "))
            except EOFError:
                return None
            except KeyboardInterrupt as exc:
                if from_outside(exc):  # SIGTERM or an outside SIGINT: exit 143 or 130
                    raise
                return None  # Ctrl-C typed at the prompt: the person leaves, as with /quit
            cleaned = clean_reply(text)
            if len(cleaned) > MAX_REPLY_CHARS:
                _too_long(self._notice, len(cleaned))
                continue
            return Reply(cleaned)
