"""Typo correction towards the lexicon, with an edit bound that cannot misfire on real words.

spaCy's FUZZY operator allows max(2, round(0.3 * length)) edits, so "star"
matches "stay" and "oval" matches "over". Here the rules are stricter:

- only a token that is not an English word is ever corrected ("stay",
  "over", "heard", "across", "bed" and "ten" are words, so they never are);
- words of up to 3 letters get no edits, 4 to 6 letters one, longer ones
  two; a 3-letter word may only gain a missing letter ("blu" -> "blue",
  "pnk" -> "pink") or swap two neighbours ("rde" -> "red"), never change one;
- a 3-letter label is reached by one edit at most ("rde", "redd", "rted"
  -> "red"), so that the short labels (red, tan, hex) are in the index too;
- a transposition counts as one edit ("cirlce", "sqaure");
- the nearest form must be unique: a tie between two labels corrects nothing.

Candidates are found with a deletion index (the SymSpell idea): every form
is stored under the strings it becomes by deleting up to two letters, so a
lookup costs a handful of set probes instead of a scan of the lexicon,
which keeps a 10,000-character reply of mash fast.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from itertools import combinations
from types import MappingProxyType

MAX_EDITS = 2


def edit_bound(length: int) -> int:
    """How many edits a typed word of `length` letters may be from its correction."""
    if length <= 3:
        return 0
    if length <= 6:
        return 1
    return 2


def osa_distance(a: str, b: str, limit: int) -> int:
    """Optimal-string-alignment distance of a and b, or limit + 1 if it exceeds limit."""
    if abs(len(a) - len(b)) > limit:
        return limit + 1
    previous2: list[int] = []
    previous = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        current = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            value = min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                value = min(value, previous2[j - 2] + 1)
            current[j] = value
        if min(current) > limit:
            return limit + 1
        previous2, previous = previous, current
    return previous[-1] if previous[-1] <= limit else limit + 1


def form_bound(length: int) -> int:
    """How many edits a lexicon form of `length` letters may be from a typed word."""
    return 1 if length == 3 else edit_bound(length)


def _swapped(a: str, b: str) -> bool:
    """Whether b is a with two neighbouring letters swapped."""
    diff = [i for i in range(len(a)) if a[i] != b[i]] if len(a) == len(b) else []
    return (
        len(diff) == 2
        and diff[1] == diff[0] + 1
        and a[diff[0]] == b[diff[1]]
        and a[diff[1]] == b[diff[0]]
    )


def _deletions(word: str, depth: int) -> set[str]:
    out = {word}
    for k in range(1, min(depth, len(word)) + 1):
        for idx in combinations(range(len(word)), k):
            out.add("".join(ch for i, ch in enumerate(word) if i not in idx))
    return out


@dataclass(frozen=True)
class Corrector:
    """Maps a mistyped word to the one lexicon label it is nearest to, if any."""

    index: Mapping[str, frozenset[str]]  # deletion variant -> forms
    labels: Mapping[str, str]  # form -> the label it names
    longest: int  # length of the longest form
    depth: int = MAX_EDITS  # edits the index reaches

    @classmethod
    def build(cls, labels: Mapping[str, str], depth: int = MAX_EDITS) -> Corrector:
        """Index the one-word forms of `labels` (form -> label) for up to `depth` edits."""
        index: dict[str, set[str]] = {}
        kept: dict[str, str] = {}
        for form, label in labels.items():
            if form_bound(len(form)) == 0:  # "x" or "tv" is never reached by a typo
                continue
            kept[form] = label
            for variant in _deletions(form, depth):
                index.setdefault(variant, set()).add(form)
        return cls(
            index=MappingProxyType({k: frozenset(v) for k, v in index.items()}),
            labels=MappingProxyType(kept),
            longest=max(map(len, kept), default=0),
            depth=depth,
        )

    def correct(self, word: str, among: Callable[[str], bool] | None = None) -> str | None:
        """The form nearest to `word` within the edit bound, if all nearest forms agree.

        `among` limits the forms considered (a color slot only looks at colors).
        """
        bound = min(edit_bound(len(word)), self.depth)
        short = len(word) == 3  # one insertion ("blu" -> "blue") or a swap ("rde" -> "red")
        if short:
            bound = 1
        if bound == 0 or len(word) > self.longest + bound:
            return None
        candidates: set[str] = set()
        for variant in _deletions(word, bound):
            candidates |= self.index.get(variant, frozenset())
        best: list[str] = []
        best_distance = bound + 1
        for form in sorted(candidates):
            if among is not None and not among(form):
                continue
            if short and not (len(form) == 4 or (len(form) == 3 and _swapped(word, form))):
                continue
            limit = min(bound, form_bound(len(form)))
            distance = osa_distance(word, form, limit)
            if distance > limit:
                continue
            if distance < best_distance:
                best, best_distance = [form], distance
            elif distance == best_distance:
                best.append(form)
        if not best or len({self.labels[form] for form in best}) > 1:
            return None
        return best[0]
