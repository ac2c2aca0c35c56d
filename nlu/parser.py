"""The reply parser others code against: `Parser.parse(text, expect) -> Parse`.

Building the spaCy pipeline and its word lists takes most of a second, so a
process should build it once: `load_parser()` returns a shared instance.
"""

from __future__ import annotations

import functools
import threading

from curiobot.nlu.cues import CueBook, load_cues
from curiobot.nlu.interpret import interpret
from curiobot.nlu.lexicon import Lexicon, load_lexicon
from curiobot.nlu.normalize import clean
from curiobot.nlu.parse import EXPECTS, Expect, Parse
from curiobot.nlu.pipeline import Pipeline

#: Replies longer than this are refused unparsed: Parse(intent="none",
#: too_long=True). No one types an answer this long, and the cap keeps the
#: time of one parse bounded (spaCy itself refuses 1,000,000 characters).
MAX_REPLY_CHARS = 20_000


class Parser:
    """Turns one free-text reply into an intent and labels, given what was asked."""

    def __init__(self, lexicon: Lexicon | None = None, cues: CueBook | None = None) -> None:
        self.lexicon: Lexicon = lexicon if lexicon is not None else load_lexicon()
        self.cues: CueBook = cues if cues is not None else load_cues()
        self._pipeline = Pipeline(self.lexicon, self.cues)

    def parse(self, text: str, expect: Expect = None) -> Parse:
        """Parse a reply to a question about an object, a color or a shape.

        `expect` is what the question asked for; it decides which slot a word
        outside the lexicon fills. With None (no question), such a word is read
        as on an object question. Raises ValueError for an unknown `expect`
        and TypeError for a text that is not a str; every str gives a Parse.
        """
        if expect is not None and expect not in EXPECTS:
            raise ValueError(f"expect must be one of {', '.join(EXPECTS)} or None, not {expect!r}")
        if not isinstance(text, str):
            raise TypeError(f"text must be a str, not {type(text).__name__}")
        if len(text) > MAX_REPLY_CHARS:
            return Parse(intent="none", too_long=True)
        cleaned = clean(text)
        if len(cleaned) > min(4 * MAX_REPLY_CHARS, self._pipeline.max_length):
            return Parse(intent="none", too_long=True)  # Unicode normalization can lengthen
        if not cleaned:
            return Parse(intent="none")
        return interpret(self._pipeline.analyze(cleaned), expect, self.cues)


_LOCK = threading.Lock()


@functools.cache
def _shared() -> Parser:
    return Parser()


def load_parser() -> Parser:
    """The process-wide parser with the bundled lexicon and cues, built on first use.

    Safe to call from several threads at once (the chat builds it on a
    background thread while the first question is shown): it is built once.
    """
    with _LOCK:
        return _shared()
