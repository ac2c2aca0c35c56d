"""NLU: turns a human's free-text reply into an intent and feature and object labels.

`load_parser().parse(text, expect)` is the whole interface; see nlu/parser.py.
Importing this package is cheap: spaCy loads when the first Parser is built.
nlu/ is generic: it imports nothing from scenes/, core/ or chat/.
"""

from curiobot.nlu.cues import CueBook, load_cues
from curiobot.nlu.lexicon import Lexicon, LexiconError, Term, load_lexicon
from curiobot.nlu.parse import INTENTS, Expect, Intent, Parse, expects
from curiobot.nlu.parser import MAX_REPLY_CHARS, Parser, load_parser

__all__ = [
    "INTENTS",
    "MAX_REPLY_CHARS",
    "CueBook",
    "Expect",
    "Intent",
    "Lexicon",
    "LexiconError",
    "Parse",
    "Parser",
    "Term",
    "expects",
    "load_cues",
    "load_lexicon",
    "load_parser",
]
