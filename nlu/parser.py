"""The reply parser others code against: `Parser.parse(text, expect, question) -> Parse`.

Building the spaCy pipeline and its word lists takes most of a second, so a
process should build it once: `load_parser()` returns a shared instance.
"""

from __future__ import annotations

import functools
import re
import threading

from curiobot.nlu.cues import CueBook, load_cues
from curiobot.nlu.interpret import Context, context_of, interpret
from curiobot.nlu.lexicon import Lexicon, load_lexicon
from curiobot.nlu.normalize import clean
from curiobot.nlu.parse import OBJECT, Expect, Parse
from curiobot.nlu.pipeline import Item, Pipeline

#: Replies longer than this are refused unparsed: Parse(intent="none",
#: too_long=True). No answer to "What is the color of ...?" is this long, and
#: the cap keeps the time of one parse bounded (spaCy itself refuses 1,000,000
#: characters). The chat refuses longer replies with the same limit.
MAX_REPLY_CHARS = 2_000

#: Analyses kept per parser, by cleaned text. The simulated human of a batch says
#: a few hundred distinct replies ("It is a red star.") thousands of times, and a
#: question's text recurs across the strategies of a scene; an analysis is a pure
#: function of the cleaned text, so a kept one is the one a new analysis would give.
#: Bounded, so that a long chat or batch keeps at most this many (a few MB).
ANALYSIS_CACHE = 8192
#: Question contexts kept per parser, by question text (pure, as above).
CONTEXT_CACHE = 4096

#: Words of a question that say what it asks for, beside the features' own names.
_TYPE_WORDS: dict[str, str] = {"colour": "color", "label": OBJECT, "object": OBJECT}


class Parser:
    """Turns one free-text reply into an intent and labels, given what was asked."""

    def __init__(self, lexicon: Lexicon | None = None, cues: CueBook | None = None) -> None:
        self.lexicon: Lexicon = lexicon if lexicon is not None else load_lexicon()
        self.cues: CueBook = cues if cues is not None else load_cues()
        self._pipeline = Pipeline(self.lexicon, self.cues)
        #: What a question may ask for: "object" or one of the lexicon's features.
        self.expects: tuple[str, ...] = (OBJECT, *self.lexicon.features)
        types = {**{f: f for f in self.lexicon.features}, **_TYPE_WORDS}
        self._types = types
        # The first of these words in a question says what it asks for.
        self._type_word = re.compile(r"\b(" + "|".join(map(re.escape, types)) + r")\b")
        # The chat asks the same question again after "which one?", and a batch
        # asks the same questions under each strategy; the analysis is kept rather
        # than redone.
        self._context = functools.lru_cache(maxsize=CONTEXT_CACHE)(self._context_uncached)
        self._analysis = functools.lru_cache(maxsize=ANALYSIS_CACHE)(self._analyze_uncached)

    def clear_cache(self) -> None:
        """Forget the kept analyses and question contexts: the next parse of any
        text is computed afresh (what a benchmark of a first reading measures)."""
        self._analysis.cache_clear()
        self._context.cache_clear()

    def parse(self, text: str, expect: Expect = None, question: str | None = None) -> Parse:
        """Parse a reply to a question about an object, a color or a shape.

        `expect` is what the question asked for; it decides which slot a word
        outside the lexicon fills. With None (no question), such a word is read
        as on an object question. `question` is the question's own text, if
        known: labels of it that the reply repeats on a question of another
        type are echoes, not answers ("What is the color of the object below
        the cross?" - "the red cross" gives red), and without `expect` the
        question's type word ("color", "shape", "label") sets it. Raises
        ValueError for an unknown `expect` and TypeError for a text or
        question that is not a str; every str gives a Parse.
        """
        if expect is not None and expect not in self.expects:
            raise ValueError(
                f"expect must be one of {', '.join(self.expects)} or None, not {expect!r}"
            )
        if not isinstance(text, str):
            raise TypeError(f"text must be a str, not {type(text).__name__}")
        if question is not None and not isinstance(question, str):
            raise TypeError(f"question must be a str or None, not {type(question).__name__}")
        context = self._context(question[:MAX_REPLY_CHARS]) if question else None
        if expect is None and context is not None:
            expect = context.expect
        if len(text) > MAX_REPLY_CHARS:
            return Parse(intent="none", too_long=True)
        cleaned = clean(text)
        if len(cleaned) > min(4 * MAX_REPLY_CHARS, self._pipeline.max_length):
            return Parse(intent="none", too_long=True)  # Unicode normalization can lengthen
        if not cleaned:
            return Parse(intent="none")
        return interpret(
            self._analysis(cleaned),
            expect,
            self.cues,
            self.lexicon,
            self._pipeline.color_names,
            context,
        )

    def _analyze_uncached(self, cleaned: str) -> tuple[Item, ...]:
        """The pipeline's items of a cleaned text, as a tuple: the cached value is shared
        by every parse of that text, so it must not be a list a reader could change."""
        return tuple(self._pipeline.analyze(cleaned))

    def _context_uncached(self, question: str) -> Context:
        cleaned = clean(question)
        found = self._type_word.search(cleaned)
        expect = self._types[found.group(1)] if found else None
        return context_of(self._analysis(cleaned), expect, self.cues)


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
