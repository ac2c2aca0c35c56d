"""Generated word lists: real color names, and the spelling of English words.

Two judgements of open vocabulary need more than the lexicon:

- is a word a color name at all? A color question answered "fair enough" or
  "the screen" names no color, while "chartreuse" and "dusty rose" do. The
  answer comes from `color_names.txt`, the xkcd color-survey names and the
  CSS color keywords (generated from matplotlib by make_color_names.py, so
  that matplotlib is never imported at run time);
- is a word outside every vocabulary a word a person could mean
  ("blorange") or keyboard mash ("asdfgh")? `letter_trigrams.txt` holds the
  letter trigrams of English words (make_letter_trigrams.py); a novel word is
  plausible when it is spelled with them only.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources

from curiobot.nlu.fuzzy import Corrector
from curiobot.nlu.lexicon import LexiconError


def _read(name: str) -> list[str]:
    try:
        text = resources.files("curiobot.nlu").joinpath(f"data/{name}").read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LexiconError(f"cannot read bundled {name}: {exc}") from exc
    return [line for line in text.splitlines() if line.strip() and not line.startswith("#")]


@dataclass(frozen=True)
class ColorNames:
    """Color names people use, keyed as the parser keys words (lowercase, single spaces)."""

    names: frozenset[str]
    longest: int  # words in the longest name
    corrector: Corrector  # over the long one-word names, one edit deep

    #: An English word one edit from a color name of the survey is that color
    #: ("vermilion"; the survey spells it "vermillion") from this length on.
    #: Shorter English words near a color name are other words ("saloon" is
    #: one edit from salmon), and a non-word near one ("grurple", one edit
    #: from "blurple") may be a new coinage: the robot asks about those.
    MIN_WORD = 8

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def spelling_of(self, word: str) -> str | None:
        """The one-word color name an English `word` spells differently, if any."""
        if len(word) < self.MIN_WORD:
            return None
        return self.corrector.correct(word)


def load_color_names() -> ColorNames:
    names = frozenset(line.split("\t", 1)[0] for line in _read("color_names.txt"))
    single = {n: n for n in names if " " not in n and len(n) >= ColorNames.MIN_WORD - 1}
    return ColorNames(
        names=names,
        longest=max((len(n.split()) for n in names), default=0),
        corrector=Corrector.build(single, depth=1),
    )


@dataclass(frozen=True)
class Spelling:
    """Letter trigrams of English words: tells a novel word from keyboard mash."""

    trigrams: frozenset[str]
    min_length: int = 4  # shorter novel words ("zx", "qwe") are never taken for words

    def plausible(self, word: str) -> bool:
        """Whether `word` (lowercase letters) is spelled like an English word."""
        if len(word) < self.min_length or not (word.isascii() and word.isalpha()):
            return False
        padded = f"^{word}$"
        return all(padded[i : i + 3] in self.trigrams for i in range(len(padded) - 2))


def load_spelling() -> Spelling:
    return Spelling(
        trigrams=frozenset(g for line in _read("letter_trigrams.txt") for g in line.split())
    )
