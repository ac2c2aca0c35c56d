"""Typo repair: it fixes non-words near a label and never turns an English word into one."""

from __future__ import annotations

import pytest

from curiobot.nlu import Parser
from curiobot.nlu.fuzzy import Corrector, edit_bound, osa_distance

# Words that spaCy's FUZZY operator would take for labels (the list).
FALSE_FRIENDS = {
    "stay": "star",
    "over": "oval",
    "heard": "heart",
    "across": "cross",
    "bed": "red",
    "ten": "tan",
}
SENTENCES = [
    "stay there",
    "over here",
    "I heard you",
    "across the room",
    "go to bed",
    "I counted ten",
    "please stay",
    "it fell over",
    "have you heard",
    "walk across",
    "ten of us",
    "heard it over the radio",
]


@pytest.mark.parametrize("sentence", SENTENCES)
@pytest.mark.parametrize("expect", ["object", "color", "shape", None])
def test_false_friends_in_sentences_give_no_label(parser: Parser, sentence: str, expect) -> None:
    result = parser.parse(sentence, expect)
    assert (result.color, result.shape, result.object) == (None, None, None), result
    assert result.intent != "answer"


@pytest.mark.parametrize("word", sorted(FALSE_FRIENDS))
@pytest.mark.parametrize("expect", ["object", "color", "shape", None])
def test_false_friends_alone_never_become_the_label_they_resemble(
    parser: Parser, word: str, expect
) -> None:
    result = parser.parse(word, expect)
    assert FALSE_FRIENDS[word] not in (result.color, result.shape), result
    assert result.color not in parser.lexicon.colors
    assert result.shape not in parser.lexicon.shapes


@pytest.mark.parametrize(
    ("typo", "label"),
    [
        ("octagn", "octagon"),
        ("trapizoid", "trapezoid"),
        ("yelow", "yellow"),
        ("cirlce", "circle"),
        ("sqaure", "square"),
        ("paralellogram", "parallelogram"),
        ("blu", "blue"),
        ("yellowwww", "yellow"),
        ("REDDDD", "red"),
    ],
)
def test_typos_of_labels_are_repaired(parser: Parser, typo: str, label: str) -> None:
    result = parser.parse(typo)
    assert label in (result.color, result.shape), result


@pytest.mark.parametrize(
    "mash", ["asdfgh", "qwertyuiop", "jkjkjk", "zxcvbnm", "sdfsdf ghjk", "qqqqqq", "kkkk"]
)
@pytest.mark.parametrize("expect", ["object", "color", "shape"])
def test_keyboard_mash_is_no_label(parser: Parser, mash: str, expect: str) -> None:
    result = parser.parse(mash, expect)
    assert result.intent == "none" and not result.has_label, result


def test_edit_bound_grows_with_length() -> None:
    assert [edit_bound(n) for n in (1, 3, 4, 6, 7, 13)] == [0, 0, 1, 1, 2, 2]


@pytest.mark.parametrize(
    ("a", "b", "distance"),
    [("star", "star", 0), ("star", "stars", 1), ("cirlce", "circle", 1), ("red", "bed", 1),
     ("octagn", "octagon", 1), ("abc", "xyz", 3)],
)  # fmt: skip
def test_osa_distance(a: str, b: str, distance: int) -> None:
    assert osa_distance(a, b, 5) == distance
    assert osa_distance(b, a, 5) == distance
    assert osa_distance(a, b, distance - 1) == distance  # over the limit: limit + 1


def test_osa_distance_stops_at_its_limit() -> None:
    assert osa_distance("parallelogram", "pentagon", 2) == 3


def test_corrector_refuses_ties_between_labels() -> None:
    corrector = Corrector.build({"green": "green", "grey": "grey", "gray": "grey"})
    assert corrector.correct("gren") is None  # one edit from green and from grey
    assert corrector.correct("grey") == "grey"
    assert corrector.correct("gry") in ("grey", "gray")  # a tie between forms of one label
