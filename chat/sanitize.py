"""Terminal-safe text: what came from a file or a reply never reaches the terminal raw.

A label in a knowledge file, a line of a transcript or a file name can hold
escape sequences (`\\x1b[2J`, `\\x1b]0;title\\x07`) that would move the cursor,
recolor the screen or fake output. Everything printed that did not come from
the program's own wording goes through `terminal_safe`, which shows each
control character as a visible escape (`\\x1b`) instead of sending it: the
reader still sees what the file held, and the terminal obeys none of it.

Unicode's bidirectional overrides and line separators are treated the same
way, as they reorder or break what the reader sees just as well.
"""

from __future__ import annotations

import unicodedata

#: Bidirectional embeddings, overrides and isolates, and the line and paragraph separators.
_INVISIBLE_CONTROLS = frozenset(
    "\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u2028\u2029"
)


def is_control(ch: str) -> bool:
    """Whether a character can change what the terminal shows (C0, DEL, C1, bidi, separators)."""
    return unicodedata.category(ch) == "Cc" or ch in _INVISIBLE_CONTROLS


def has_control(text: str) -> bool:
    return any(is_control(ch) for ch in text)


def _visible(ch: str) -> str:
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def terminal_safe(text: str) -> str:
    """`text` with every control character shown as a visible escape; one line, printable."""
    if not has_control(text):
        return text
    return "".join(_visible(ch) if is_control(ch) else ch for ch in text)


def one_line(text: object) -> str:
    """A message as one terminal-safe line: whitespace runs (newlines too) become one space."""
    return terminal_safe(" ".join(str(text).split()))
