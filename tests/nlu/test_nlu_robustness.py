"""Any text gives a valid Parse, fast enough, and the parser's contract holds."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curiobot.nlu import INTENTS, MAX_REPLY_CHARS, Parse, Parser, expects, load_parser

WORDS = [
    "red", "gray", "octagn", "plus", "not", "no", "it's", "isn't", "a", "the", "which",
    "i", "think", "dunno", "quit", "help", "yes", "mug", "blob", "teal", "light", "blue",
    "stay", "over", "heard", "across", "bed", "ten", "asdfgh", "-ish", "reddish", "?",
    ",", "...", "🙂", "\u200b", "é", "ﷺ", "\x00", "\ud800", "2", "there are", "but",
]  # fmt: skip
SEPARATORS = st.sampled_from([" ", "", ", ", "-", "\n", "\t", "  ", "!", "'"])


@st.composite
def replies(draw: st.DrawFn) -> str:
    """Text built from the parser's own words, stray Unicode, and repetition up to 10,000 chars."""
    parts = draw(st.lists(st.one_of(st.sampled_from(WORDS), st.text(max_size=12)), max_size=40))
    seps = draw(st.lists(SEPARATORS, min_size=len(parts), max_size=len(parts)))
    text = "".join(p + s for p, s in zip(parts, seps, strict=True))
    repeat = draw(st.integers(min_value=1, max_value=400))
    return (text * repeat)[:10_000]


def check_valid(result: Parse, parser: Parser) -> None:
    assert isinstance(result, Parse)
    assert result.intent in INTENTS
    for label in (result.color, result.shape, result.object):
        assert label is None or (isinstance(label, str) and label == label.lower() and label)
    if result.color is not None and result.shape is not None:
        assert result.object == f"{result.color} {result.shape}"
    if result.intent != "answer":
        assert (result.color, result.shape, result.object) == (None, None, None)
        assert not (result.hedged or result.corrected or result.new_words)
        assert not (result.unconfirmed or result.choices)
    else:
        assert result.has_label or result.needs_question
    known = parser.lexicon.colors | parser.lexicon.shapes
    outside = {x for x in (result.color, result.shape) if x is not None and x not in known}
    assert outside <= set(result.new_words)
    # nothing the robot would learn is negated, or waiting to be confirmed
    learned = {result.color, result.shape, result.object} - {None}
    assert not learned & set(result.negated.flat())
    assert result.color not in result.unconfirmed.color
    assert result.shape not in result.unconfirmed.shape
    got = result.to_json()
    assert {"intent", "color", "shape", "object"} <= set(got)
    assert json.loads(json.dumps(got)) == got


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(text=replies(), expect=st.sampled_from([None, *expects()]))
def test_any_built_text_parses_to_a_valid_result(text: str, expect) -> None:
    parser = load_parser()
    check_valid(parser.parse(text, expect), parser)


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=10_000), expect=st.sampled_from([None, *expects()]))
def test_any_unicode_text_parses_to_a_valid_result(text: str, expect) -> None:
    parser = load_parser()
    check_valid(parser.parse(text, expect), parser)


def test_a_megabyte_is_refused_not_parsed(parser: Parser) -> None:
    result = parser.parse("red star " * 120_000)
    assert result == Parse(intent="none", too_long=True)
    assert result.to_json()["too_long"] is True


def test_longest_accepted_reply_is_parsed(parser: Parser) -> None:
    text = ("well " * MAX_REPLY_CHARS)[: MAX_REPLY_CHARS - 10] + " red star"
    assert len(text) <= MAX_REPLY_CHARS
    result = parser.parse(text)
    assert not result.too_long
    assert (result.color, result.shape) == ("red", "star")


def test_unicode_that_grows_under_normalization_is_bounded(parser: Parser) -> None:
    # U+FDFA becomes 18 characters under NFKC; the parser must still answer.
    result = parser.parse("\ufdfa" * MAX_REPLY_CHARS)
    check_valid(result, parser)


def test_bad_arguments_are_errors(parser: Parser) -> None:
    with pytest.raises(ValueError, match="expect"):
        parser.parse("red", "weight")
    with pytest.raises(TypeError):
        parser.parse(b"red")  # type: ignore[arg-type]


def test_load_parser_is_shared() -> None:
    assert load_parser() is load_parser()


def test_parse_is_frozen(parser: Parser) -> None:
    result = parser.parse("red star")
    with pytest.raises(AttributeError):
        result.color = "blue"  # type: ignore[misc]


@pytest.mark.parametrize(
    ("text", "expect", "new_words"),
    [
        ("a teal blob", "object", ("blob",)),
        ("it's a mug", "object", ("mug",)),
        ("chartreuse", "color", ("chartreuse",)),
        ("it's a squiggle", "shape", ("squiggle",)),
        ("a red circle", "object", ()),
        ("two coffee mugs", "object", ()),  # a number vetoes new words
        ("coffee mugs", "object", ("coffee mug",)),
        ("a white dove", "object", ("dove",)),  # not the verb's lemma "dive"
    ],
)
def test_new_words_are_the_open_vocabulary_labels(
    parser: Parser, text: str, expect: str, new_words: tuple[str, ...]
) -> None:
    assert parser.parse(text, expect).new_words == new_words


def test_rejected_labels_are_reported(parser: Parser) -> None:
    assert parser.parse("not red, blue", "color").rejected == ("red",)
    assert parser.parse("it's not a star", "shape").rejected == ("star",)
    assert parser.parse("red", "color").rejected == ()


def test_the_question_decides_the_slot_of_a_new_word(parser: Parser) -> None:
    assert parser.parse("squiggle", "shape").shape == "squiggle"
    assert parser.parse("squiggle", "object").object == "squiggle"
    assert parser.parse("a teal blob", "color").shape is None  # the shape was not asked
    # A color must be a color name: "squiggle" names a thing, never a color.
    assert parser.parse("squiggle", "color").color is None
    assert parser.parse("chartreuse", "color").color == "chartreuse"


def test_kept_analyses_read_as_fresh_ones(parser: Parser) -> None:
    """A reply parsed again, from the kept analysis or after forgetting it, parses the same."""
    question = "What is the label of the object to the left of the red circle?"
    first = parser.parse("it's a blue staar", "object", question=question)
    kept = parser.parse("it's a blue staar", "object", question=question)
    parser.clear_cache()
    fresh = parser.parse("it's a blue staar", "object", question=question)
    assert first == kept == fresh
    assert fresh.color == "blue" and fresh.shape == "star"
