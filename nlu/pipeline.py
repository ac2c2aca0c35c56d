"""The spaCy side of the parser: tokenize, lemmatize, repair typos, match labels and cues.

No trained English model can be downloaded here, so the pipeline is
`spacy.blank("en")` (rule tokenizer) plus the lookup lemmatizer's table of
spacy-lookups-data (lowercase forms -> lemmas, "mugs" -> "mug"), and rules
on top:

1. every token gets a normal form in `Token.norm_`: contraction pieces from
   the tokenizer ("n't" -> "not"), "-ish" colors ("reddish" -> "red"),
   stretched letters ("yellowww"), and typos of lexicon words for tokens that
   are not English words ("octagn" -> "octagon", never "stay" -> "star");
2. one PhraseMatcher over those normal forms finds lexicon terms ("light
   blue", "plus sign") and cue phrases ("no idea", "i think");
3. overlapping matches are resolved longest first, so "not sure" is a
   don't-know and not a negation.

The result is a flat list of `Item`s, which nlu/interpret.py reads.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from curiobot.nlu.cues import INTENT_ROLES, ROLES, CueBook
from curiobot.nlu.fuzzy import Corrector
from curiobot.nlu.lexicon import Lexicon, LexiconError, Term, words_of
from curiobot.nlu.normalize import clean, squeeze
from curiobot.nlu.vocabulary import Vocabulary, load_vocabulary

if TYPE_CHECKING:
    from spacy.language import Language
    from spacy.matcher import PhraseMatcher
    from spacy.tokens import Doc, Token

ItemKind = Literal["label", "cue", "word", "punct"]

#: Normal form given to numerals ("2", "10"), so that "there are <num>" matches them.
NUMERAL = "#num"
#: Characters of a token that ends a clause ("red, no, blue"; "red... sorry").
_CLAUSE_PUNCT = frozenset(",.;:!?-()[]{}")

# Match priority when two matches cover the same tokens with the same length:
# lexicon terms first, then intent cues (the more specific first), then the rest.
_PRIORITY: dict[str, int] = {
    name: rank
    for rank, name in enumerate(
        (
            "color",
            "shape",
            "intensifier",
            "clarify",
            "dont_know",
            "help",
            "quit",
            "deny",
            "affirm",
            "chitchat",
            "hedge",
            "correction",
            "negator",
            "assertion",
            "break",
            "modifier",
            "frame",
        )
    )
}
assert set(_PRIORITY) == {"color", "shape", "intensifier", *ROLES}


@dataclass(frozen=True)
class Item:
    """A label, a cue phrase, a single word or a punctuation mark of a reply."""

    kind: ItemKind
    start: int  # first token index
    end: int  # one past the last token index
    text: str  # the normal forms of its tokens, joined by spaces
    role: str  # label: color/shape/intensifier; cue: its role; word: content/stop/mash/number
    label: str = ""  # label: the canonical label; word: its singular noun form, else itself
    noun: bool = False  # word: can name a thing
    adjective: bool = False  # word: can describe one
    hedged: bool = False  # label: said with "-ish"
    fixed: bool = False  # label: repaired from a typo


class Pipeline:
    """spaCy objects and word lists, built once per process (see load_parser)."""

    def __init__(self, lexicon: Lexicon, cues: CueBook) -> None:
        import spacy
        from spacy.matcher import PhraseMatcher
        from spacy.util import load_language_data, registry

        self.lexicon = lexicon
        self.cues = cues
        self.nlp: Language = spacy.blank("en")
        # The lookup lemmatizer's table from spacy-lookups-data, used as a plain
        # dict: spaCy's own lemmatizer component would store it as a hashed
        # Table (a tenth of a second of the one-second load budget), and the
        # vocabulary needs its word forms, which a Table does not keep.
        files = registry.lookups.get("en")
        self.lemmas: dict[str, str] = load_language_data(files["lemma_lookup"])
        for many, one in lexicon.plurals.items():  # the table says "crosses" -> "crosse"
            if " " not in many:
                self.lemmas[many] = one.rsplit(" ", 1)[-1]

        cue_words = words_of(p for role in ROLES for p in cues.of(role))
        self._label_forms = lexicon.single_forms
        self.vocab: Vocabulary = load_vocabulary(
            self.lemmas,
            load_language_data(files["lemma_index"]),
            extra=cue_words | words_of(lexicon.terms) | set(cues.norms),
        )
        self.corrector = Corrector.build(
            {
                form: term.label
                for form, term in lexicon.terms.items()
                if " " not in form and term.kind != "intensifier"
            }
        )
        self.matcher: PhraseMatcher = PhraseMatcher(self.nlp.vocab, attr="NORM")
        self._add_patterns()

    # -- patterns ---------------------------------------------------------------

    def _pattern(self, phrase: str) -> Doc:
        doc = self.nlp.make_doc(clean(phrase).replace("<num>", "9"))
        self._normalize(doc)
        return doc

    def _add_patterns(self) -> None:
        by_key: dict[str, list[Doc]] = {}
        seen: dict[tuple[str, ...], str] = {}

        def add(key: str, phrase: str) -> None:
            variants = [phrase]
            if "<num>" in phrase:
                variants += [phrase.replace("<num>", q) for q in self.cues.quantifiers]
            for variant in variants:
                doc = self._pattern(variant)
                norms = tuple(t.norm_ for t in doc)
                other = seen.get(norms)
                if other is not None and other != key and key not in ("color", "shape"):
                    raise LexiconError(f"cues: {variant!r} is both {other} and {key}")
                seen[norms] = key
                by_key.setdefault(key, []).append(doc)

        for form, term in self.lexicon.terms.items():
            add(term.kind, form)
        for role in (*INTENT_ROLES, *[r for r in ROLES if r not in INTENT_ROLES]):
            for phrase in self.cues.of(role):
                add(role, phrase)
        for key, docs in by_key.items():
            self.matcher.add(key, docs)

    # -- token normal forms -------------------------------------------------------

    def _known(self, word: str) -> bool:
        return word in self._label_forms or self.vocab.is_word(word)

    def _ish_color(self, word: str) -> str | None:
        """The color an -ish word hedges, if any: "reddish" -> "red", "bluish" -> "blue"."""
        if not word.endswith("ish") or len(word) < 6:
            return None
        stem = word[:-3]
        for form in (stem, stem + "e", stem[:-1] if stem[-1:] == stem[-2:-1] else ""):
            if form and self.lexicon.is_color(form):
                return form
        return None

    def _normalize(self, doc: Doc) -> tuple[list[bool], list[bool]]:
        """Set every token's norm_; return which tokens were -ish colors and typo repairs."""
        ish = [False] * len(doc)
        fixed = [False] * len(doc)
        norms = self.cues.norms
        for i, token in enumerate(doc):
            word = token.lower_
            if word in norms:
                token.norm_ = norms[word]
                continue
            if token.like_num and not token.is_alpha:
                token.norm_ = NUMERAL
                continue
            if not token.is_alpha:
                continue  # punctuation, contraction pieces ("n't"), emoticons keep spaCy's norm
            color = self._ish_color(word)
            if color is not None:
                token.norm_ = color
                ish[i] = True
                continue
            if self._known(word) or token.norm_ != word:
                continue  # a word, or a piece the tokenizer normalized ("ca" -> "can")
            repaired = self._repair(word)
            if repaired is not None:
                token.norm_ = repaired
                fixed[i] = repaired not in (squeeze(word, 2), squeeze(word, 1))
        return ish, fixed

    def _repair(self, word: str) -> str | None:
        """A known spelling of a word that is not an English word, or None (keyboard mash)."""
        # Stretched letters ("yellowww", "nooo"); never down to one letter, or
        # "qqqq" would read as "q" (quit).
        squeezed = [form for form in (squeeze(word, 2), squeeze(word, 1)) if len(form) > 1]
        for known in (self._label_forms.__contains__, self.vocab.is_word):
            # A label first: "redddd" is "red", not the verb "redd".
            for form in squeezed:
                if form != word and known(form):
                    return form
        for form in dict.fromkeys(squeezed):
            fixed = self.corrector.correct(form)
            if fixed is not None:
                return fixed
        return None

    # -- analysis -----------------------------------------------------------------

    @property
    def max_length(self) -> int:
        """The longest cleaned text spaCy accepts (it refuses more, error E088)."""
        return int(self.nlp.max_length)

    def analyze(self, cleaned: str) -> list[Item]:
        """The items of a reply already passed through `clean`, in order."""
        doc = self.nlp.make_doc(cleaned)
        ish, fixed = self._normalize(doc)
        taken = [False] * len(doc)
        items: list[Item] = []
        strings = self.nlp.vocab.strings
        matches = sorted(
            ((strings[key], start, end) for key, start, end in self.matcher(doc)),
            key=lambda m: (m[1] - m[2], _PRIORITY[m[0]], m[1]),
        )
        for key, start, end in matches:
            if any(taken[start:end]):
                continue
            taken[start:end] = [True] * (end - start)
            items.append(self._span_item(doc, key, start, end, ish, fixed))
        for i, token in enumerate(doc):
            if not taken[i] and not token.is_space:
                item = self._word_item(token, i)
                if item is not None:
                    items.append(item)
        items.sort(key=lambda it: it.start)
        return items

    def _span_item(
        self, doc: Doc, key: str, start: int, end: int, ish: list[bool], fixed: list[bool]
    ) -> Item:
        text = " ".join(t.norm_ for t in doc[start:end])
        if key in ("color", "shape", "intensifier"):
            term: Term | None = self.lexicon.terms.get(text)
            return Item(
                kind="label",
                start=start,
                end=end,
                text=text,
                role=key,
                label=term.label if term is not None else text,
                hedged=any(ish[start:end]),
                fixed=any(fixed[start:end]),
            )
        return Item(kind="cue", start=start, end=end, text=text, role=key)

    def _word_item(self, token: Token, i: int) -> Item | None:
        text = token.norm_
        if all(ch in _CLAUSE_PUNCT for ch in token.text):
            return Item(kind="punct", start=i, end=i + 1, text=token.text, role="punct")
        if text == NUMERAL or token.like_num:
            role = "number"
        elif not any(ch.isalpha() for ch in token.text):
            return None  # quotes, emoticons, stray symbols carry nothing
        elif self.vocab.is_stop(text):
            role = "stop"
        elif token.is_alpha and self.vocab.is_word(text):
            role = "content"
        else:
            role = "mash"
        lemma = self.lemmas.get(text, text)
        # The lookup table ignores parts of speech ("dove" -> "dive"), so a
        # word that is a noun itself keeps its form; "mugs" becomes "mug".
        base = lemma if text not in self.vocab.nouns and lemma in self.vocab.nouns else text
        return Item(
            kind="word",
            start=i,
            end=i + 1,
            text=text,
            role=role,
            label=base,
            noun=role == "content" and self.vocab.is_noun(text, lemma),
            adjective=role == "content" and self.vocab.is_adjective(text),
        )


def phrases_in(items: Iterable[Item], role: str) -> list[Item]:
    """The cue items of one role."""
    return [it for it in items if it.kind == "cue" and it.role == role]
