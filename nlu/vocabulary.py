"""General English vocabulary, to tell real words from keyboard mash and nouns from the rest.

Open vocabulary needs two judgements no label list can make: is "squiggle" a
word at all (unlike "asdfgh"), and can it name a thing (a noun, unlike
"heard")? Both come from the word lists that ship with spacy-lookups-data:
the WordNet-derived lemma index (nouns, adjectives, verbs, adverbs) and the
lookup lemmatizer's table of inflected forms, plus spaCy's English stop
words. Nothing is downloaded.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Vocabulary:
    """Word sets for one language; every word is lowercase."""

    words: frozenset[str]  # every known word form, inflected ones included
    nouns: frozenset[str]  # noun lemmas
    adjectives: frozenset[str]  # adjective lemmas
    stop_words: frozenset[str]

    def is_word(self, word: str) -> bool:
        return word in self.words

    def is_noun(self, word: str, lemma: str | None = None) -> bool:
        return word in self.nouns or (lemma is not None and lemma in self.nouns)

    def is_adjective(self, word: str) -> bool:
        return word in self.adjectives

    def is_stop(self, word: str) -> bool:
        return word in self.stop_words


def load_vocabulary(
    lemma_lookup: Mapping[str, str],
    lemma_index: Mapping[str, Iterable[str]],
    extra: Iterable[str] = (),
) -> Vocabulary:
    """English vocabulary from the spacy-lookups-data tables.

    `lemma_lookup` is the lookup lemmatizer's table (form -> lemma) and
    `lemma_index` the lemma lists by part of speech ("noun", "adj", "verb",
    "adv"); `extra` adds the parser's own words (labels, cue words), which
    count as words whatever the tables say.
    """
    from spacy.lang.en.stop_words import STOP_WORDS

    # The tables also hold multiword entries ("ice_cream") and numerals. They
    # are kept unfiltered: a token never looks like them, and filtering 150,000
    # strings would cost a tenth of the load budget.
    nouns = frozenset(lemma_index["noun"])
    adjectives = frozenset(lemma_index["adj"])
    stops = frozenset(w.lower() for w in STOP_WORDS)
    words = frozenset().union(
        nouns,
        adjectives,
        lemma_index["verb"],
        lemma_index["adv"],
        lemma_lookup.keys(),
        lemma_lookup.values(),
        stops,
        extra,
    )
    return Vocabulary(words=words, nouns=nouns, adjectives=adjectives, stop_words=stops)
