"""Text cleanup before tokenization: what people type is not what the lexicon spells.

Replies come with capitals, curly quotes, emoji, hyphens ("dark-green",
"heart-shaped", "magenta-ish") and stretched letters ("yellowww"). The
lookup lemmatizer only works on lowercase text, so everything is lowercased
here, once.
"""

from __future__ import annotations

import re
import unicodedata

# Quotes and dashes people type instead of the ASCII ones.
_TRANSLATE = str.maketrans(
    {
        "\u2018": "'",
        "\u2019": "'",
        "\u201b": "'",
        "\u02bc": "'",
        "`": "'",
        "\u00b4": "'",
        "\u201c": '"',
        "\u201d": '"',
        "\u2010": "-",
        "\u2011": "-",
        "\u2012": "-",
        "\u2013": " - ",
        "\u2014": " - ",
        "\u2026": "...",
    }
)

# Unicode categories dropped: symbols (emoji, arrows, math signs), marks left
# over after composition (emoji variation selectors), controls and unassigned
# or private code points. Letters, digits and punctuation stay.
_DROPPED = frozenset({"So", "Sk", "Sm", "Sc", "Mn", "Me", "Cc", "Cf", "Cs", "Co", "Cn"})

# A hyphen, underscore or slash between letters joins words: read it as a space.
_JOINER = re.compile(r"(?<=[^\W\d])[-_/]+(?=[^\W\d])")
_RUN = re.compile(r"(\w)\1{2,}")


def clean(text: str) -> str:
    """Lowercase, ASCII quotes, symbols as spaces, joined words split, single spaces."""
    text = unicodedata.normalize("NFKC", text).translate(_TRANSLATE)
    if not text.isascii():
        text = "".join(
            " " if unicodedata.category(ch) in _DROPPED and ch not in "\t\n" else ch for ch in text
        )
    else:
        text = "".join(" " if (ch < " " or ch == "\x7f") else ch for ch in text)
    text = _JOINER.sub(" ", text.lower())
    return " ".join(text.split())


def squeeze(word: str, keep: int) -> str:
    """Shorten every run of 3 or more equal characters to `keep` ("yellowww" -> "yelloww")."""
    return _RUN.sub(lambda m: m.group(1) * keep, word)
