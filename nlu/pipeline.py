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
   blue", "plus sign", "diamond"), another the cue phrases ("no idea", "i
   think", "below"), their word classes spelled out ("<can> not <tell>");
   the cue matcher runs a second time on the reply without its filler
   adverbs, so that "can't really tell" and "I honestly don't know" match;
3. overlapping matches are resolved longest first, so "not sure" is a
   don't-know and not a negation;
4. words are sorted into English words, stop words, numbers, novel words
   spelled like English ("blorange") and keyboard mash ("asdfgh");
5. slot repairs: an English word that is a near miss of a shape right after a
   color ("yellow hart") or of a color right before a shape ("blew star") is
   the label, since nothing else makes sense there; and adjacent words and
   colors that together are a color name of the survey ("burnt orange",
   "dusty rose", "sea green") become that one color.

The result is a flat list of `Item`s, which nlu/interpret.py reads.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from curiobot.nlu.cues import CLASS_NAME, INTENT_ROLES, ROLES, CueBook
from curiobot.nlu.fuzzy import Corrector
from curiobot.nlu.lexicon import Lexicon, LexiconError, Term, words_of
from curiobot.nlu.normalize import clean, squeeze
from curiobot.nlu.vocabulary import Vocabulary, load_vocabulary
from curiobot.nlu.wordlists import ColorNames, Spelling, load_color_names, load_spelling

if TYPE_CHECKING:
    from spacy.language import Language
    from spacy.matcher import Matcher, PhraseMatcher
    from spacy.tokens import Doc, Token

ItemKind = Literal["label", "cue", "word", "punct"]
#: Word roles that may be read as a new label (open vocabulary).
OPEN_ROLES = frozenset({"content", "novel"})

#: Normal form given to numerals ("2", "10"), so that "there are <num>" matches them.
NUMERAL = "#num"
#: Characters of a token that ends a clause ("red, no, blue"; "red... sorry").
_CLAUSE_PUNCT = frozenset(",.;:!?-()[]{}")

#: Cue roles in match priority, after the lexicon's terms (the more specific first).
_CUE_PRIORITY: tuple[str, ...] = (
    "previous",
    "retraction",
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
    "relation",
    "assertion",
    "break",
    "meta",
    "modifier",
    "frame",
)
assert set(_CUE_PRIORITY) == set(ROLES)


def label_keys(lexicon: Lexicon) -> tuple[str, ...]:
    """The matcher keys of lexicon terms: every feature, then choices and intensifiers."""
    return (*lexicon.features, "choice", "intensifier")


@dataclass(frozen=True)
class Item:
    """A label, a cue phrase, a single word or a punctuation mark of a reply."""

    kind: ItemKind
    start: int  # first token index
    end: int  # one past the last token index
    text: str  # the normal forms of its tokens, joined by spaces
    # label: a feature (color/shape/size), choice or intensifier; cue: its role;
    # word: content/stop/mash/number/novel (not English, but spelled like it)
    role: str
    label: str = ""  # label: the canonical label; word: its singular noun form, else itself
    noun: bool = False  # word: can name a thing
    adjective: bool = False  # word: can describe one
    hedged: bool = False  # label: said with "-ish"
    fixed: bool = False  # label: repaired from a typo
    new: bool = False  # label: a color name outside the lexicon ("burnt orange")
    near: frozenset[str] = frozenset()  # word: label kinds it is a near miss of ("stay")
    plural: bool = False  # label: said in the plural ("circles"): more than one object
    verb: bool = False  # word: an -ing form of an English verb ("getting"), no name


class Pipeline:
    """spaCy objects and word lists, built once per process (see load_parser)."""

    def __init__(self, lexicon: Lexicon, cues: CueBook) -> None:
        import spacy
        from spacy.matcher import Matcher, PhraseMatcher
        from spacy.util import load_language_data, registry

        self.lexicon = lexicon
        self.cues = cues
        # Match priority when two matches cover the same tokens with the same
        # length: lexicon terms first, then intent cues, then the rest.
        keys = label_keys(lexicon)
        self._label_keys = frozenset(keys)
        self._priority = {name: rank for rank, name in enumerate((*keys, *_CUE_PRIORITY))}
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
                if " " not in form and term.kind in ("color", "shape")
            }
        )
        # Per kind, for repairs that only a slot licenses ("yellow hart").
        self._of_kind: dict[str, Callable[[str], bool]] = {
            kind: (lambda form, kind=kind: lexicon.terms[form].kind == kind)
            for kind in ("color", "shape")
        }
        self.color_names: ColorNames = load_color_names()
        self.spelling: Spelling = load_spelling()
        self.matcher: PhraseMatcher = PhraseMatcher(self.nlp.vocab, attr="NORM")
        self.cue_matcher: PhraseMatcher = PhraseMatcher(self.nlp.vocab, attr="NORM")
        self.class_matcher: Matcher = Matcher(self.nlp.vocab)
        self._class_starts: set[str] = set()  # first words of class patterns
        self._add_patterns()

    # -- patterns ---------------------------------------------------------------

    def _pattern(self, phrase: str) -> Doc:
        doc = self.nlp.make_doc(clean(phrase).replace("<num>", "9"))
        self._normalize(doc)
        return doc

    def _norms(self, text: str) -> tuple[str, ...]:
        return tuple(t.norm_ for t in self._pattern(text))

    def _token_pattern(self, phrase: str) -> list[list[dict[str, object]]]:
        """Token patterns for a phrase with "<class>" names: one set of words per class.

        A class word that is several tokens ("cannot" is "can" + "not") gets a
        pattern of its own; the one-token words of a class share one slot.
        """
        options: list[list[list[dict[str, object]]]] = []
        for k, part in enumerate(CLASS_NAME.split(phrase)):
            if k % 2 == 0:
                if part.strip():
                    options.append([[{"NORM": n} for n in self._norms(part)]])
                continue
            words = [self._norms(w) for w in self.cues.classes[part]]
            single = sorted({w[0] for w in words if len(w) == 1})
            slot: list[list[dict[str, object]]] = [[{"NORM": {"IN": single}}]] if single else []
            slot += [[{"NORM": n} for n in w] for w in words if len(w) > 1]
            options.append(slot)
        return [
            [token for piece in choice for token in piece] for choice in itertools.product(*options)
        ]

    def _add_patterns(self) -> None:
        by_key: dict[str, list[Doc]] = {}
        seen: dict[tuple[str, ...], str] = {}

        def add(key: str, phrase: str) -> None:
            if CLASS_NAME.search(phrase.replace("<num>", "")):
                # Word classes multiply spellings; a token pattern keeps them one.
                patterns = self._token_pattern(phrase)
                self.class_matcher.add(key, patterns)
                for pattern in patterns:
                    first = pattern[0]["NORM"]
                    self._class_starts.update(first["IN"] if isinstance(first, dict) else [first])
                return
            variants = [phrase]
            variants += [
                v.replace("<num>", q)
                for v in variants
                if "<num>" in v
                for q in self.cues.quantifiers
            ]
            for variant in variants:
                doc = self._pattern(variant)
                norms = tuple(t.norm_ for t in doc)
                other = seen.get(norms)
                if other is not None and other != key and key not in self._label_keys:
                    raise LexiconError(f"cues: {variant!r} is both {other} and {key}")
                seen[norms] = key
                by_key.setdefault(key, []).append(doc)

        for form, term in self.lexicon.terms.items():
            add(term.kind, form)
        for role in (*INTENT_ROLES, *[r for r in ROLES if r not in INTENT_ROLES]):
            for phrase in self.cues.of(role):
                add(role, phrase)
        for key, docs in by_key.items():
            (self.matcher if key in self._label_keys else self.cue_matcher).add(key, docs)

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
        found = [(strings[key], start, end) for key, start, end in self.matcher(doc)]
        found += [(strings[key], start, end) for key, start, end in self.cue_matcher(doc)]
        found += self._class_matches(doc)
        found += self._filler_free_matches(doc)
        matches = sorted(found, key=lambda m: (m[1] - m[2], self._priority[m[0]], m[1]))
        for key, start, end in matches:
            if any(taken[start:end]):
                continue
            taken[start:end] = [True] * (end - start)
            items.append(self._span_item(doc, key, start, end, ish, fixed))
        fillers = self.cues.fillers
        for i, token in enumerate(doc):
            if not taken[i] and not token.is_space:
                if token.norm_ in fillers:  # alone, a filler only frames an answer
                    items.append(Item("cue", i, i + 1, token.norm_, "frame"))
                    continue
                item = self._word_item(token, i)
                if item is not None:
                    items.append(item)
        items.sort(key=lambda it: it.start)
        return self._merge_color_names(self._repair_slots(self._scene_sides(items)))

    def _class_matches(self, doc: Doc, named: bool = True) -> list[tuple[Any, int, int]]:
        """Matches of the class patterns; the token Matcher only runs where one may start."""
        starts = self._class_starts
        if not any(token.norm_ in starts for token in doc):
            return []
        strings = self.nlp.vocab.strings
        found = self.class_matcher(doc)
        return [(strings[k] if named else k, s, e) for k, s, e in found]

    def _filler_free_matches(self, doc: Doc) -> list[tuple[str, int, int]]:
        """Cue matches found once the filler adverbs are taken out, in `doc`'s indices.

        Only matches that had a filler inside them are new; "not really"
        itself is matched in the reply as it stands.
        """
        fillers = self.cues.fillers
        kept = [i for i, token in enumerate(doc) if token.norm_ not in fillers]
        if len(kept) == len(doc) or not kept:
            return []
        from spacy.tokens import Doc

        bare = Doc(self.nlp.vocab, words=[doc[i].text for i in kept])
        for token, i in zip(bare, kept, strict=True):
            token.norm_ = doc[i].norm_
        strings = self.nlp.vocab.strings
        out: list[tuple[str, int, int]] = []
        for key, start, end in [*self.cue_matcher(bare), *self._class_matches(bare, named=False)]:
            first, last = kept[start], kept[end - 1] + 1
            if last - first > end - start:
                out.append((strings[key], first, last))
        return out

    def _scene_sides(self, items: list[Item]) -> list[Item]:
        """A relation onto the picture itself names a side of it: "at the center right of
        the scene" is a place, one modifier ("center right"), not "right of" an object."""
        canvas = self.cues.referents.canvas
        out: list[Item] = []
        for k, item in enumerate(items):
            rest = [
                it for it in items[k + 1 : k + 3] if not (it.kind == "cue" and it.text == "the")
            ]
            if item.kind == "cue" and item.role == "relation" and rest and rest[0].text in canvas:
                words = [w for w in item.text.split() if w not in ("to", "the", "of", "from")]
                start = item.start
                before = out[-1] if out else None
                if before is not None and before.role == "modifier" and before.end == item.start:
                    words = [*before.text.split(), *words]
                    start = before.start
                    out.pop()
                if words:
                    out.append(Item("cue", start, item.end, " ".join(words), "modifier"))
                    continue
            out.append(item)
        return out

    def _repair_slots(self, items: list[Item]) -> list[Item]:
        """Repair English words that a color or shape slot makes a label ("yellow hart")."""
        out = list(items)
        for k, item in enumerate(items):
            if item.kind != "word" or item.role != "content":
                continue
            before = items[k - 1] if k else None
            after = items[k + 1] if k + 1 < len(items) else None
            kind = ""
            if _adjacent(before, item) and _is_kind(before, "color") and not _open(after, item):
                kind = "shape"  # "yellow hart": a shape is the only reading after a color
            elif (
                _adjacent(item, after)
                and _is_kind(after, "shape")
                and not _open(before, item)
                and item.text not in self.color_names  # "pine", "rose" are colors already
            ):
                kind = "color"  # "blew star"
            if not kind:
                continue
            form = self.corrector.correct(item.text, self._of_kind[kind])
            if form is None:
                continue
            term = self.lexicon.terms[form]
            out[k] = Item("label", item.start, item.end, form, kind, label=term.label, fixed=True)
        return out

    def _merge_color_names(self, items: list[Item]) -> list[Item]:
        """Adjacent words and colors that spell one survey color name become that color."""
        out: list[Item] = []
        k = 0
        longest = self.color_names.longest
        while k < len(items):
            merged = None
            for size in range(min(longest, len(items) - k), 1, -1):
                span = items[k : k + size]
                if not all(_color_part(it) for it in span):
                    continue
                if not all(_adjacent(a, b) for a, b in itertools.pairwise(span)):
                    continue
                name = " ".join(it.label if it.kind == "label" else it.text for it in span)
                if name in self.color_names and name not in self.lexicon.terms:
                    merged = Item(
                        "label", span[0].start, span[-1].end, name, "color", label=name, new=True
                    )
                    break
            if merged is None:
                out.append(items[k])
                k += 1
            else:
                out.append(merged)
                k += size
        return out

    def _span_item(
        self, doc: Doc, key: str, start: int, end: int, ish: list[bool], fixed: list[bool]
    ) -> Item:
        text = " ".join(t.norm_ for t in doc[start:end])
        if key in self._label_keys:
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
                plural=text in self.lexicon.plurals,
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
        elif token.is_alpha and self.spelling.plausible(text):
            role = "novel"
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
            near=self._near(text) if role == "content" else frozenset(),
            verb=role == "content" and self._gerund(text),
        )

    def _gerund(self, word: str) -> bool:
        """Whether a word is the -ing form of an English verb: "getting", "making"."""
        if not word.endswith("ing") or len(word) < 6:
            return False
        stem = word[:-3]
        forms = (stem, stem + "e", stem[:-1] if stem[-1:] == stem[-2:-1] else "")
        return any(form and len(form) > 2 and self.vocab.is_word(form) for form in forms)

    def _near(self, word: str) -> frozenset[str]:
        """The label kinds an English word is a near miss of ("stay" is one edit from star)."""
        return frozenset(
            kind
            for kind, among in self._of_kind.items()
            if not (kind == "color" and word in self.color_names)
            and self.corrector.correct(word, among)
        )


def _adjacent(a: Item | None, b: Item | None) -> bool:
    return a is not None and b is not None and a.end == b.start


def _is_kind(item: Item | None, role: str) -> bool:
    return item is not None and item.kind == "label" and item.role == role


def _open(item: Item | None, neighbour: Item) -> bool:
    """Whether `item` is a word right next to `neighbour` that could be part of a name."""
    return (
        item is not None
        and item.kind == "word"
        and item.role in OPEN_ROLES
        and (item.end == neighbour.start or neighbour.end == item.start)
    )


def _color_part(item: Item) -> bool:
    """Whether an item may be one word of a color name ("burnt" of "burnt orange")."""
    if item.kind == "label":
        return item.role == "color" and not item.hedged
    return item.kind == "word" and item.role in OPEN_ROLES
