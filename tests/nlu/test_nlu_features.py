"""Features beyond color and shape are data: the size feature read from lexicon.toml."""

from __future__ import annotations

import json

import pytest

from curiobot.nlu import Parser, expects
from curiobot.nlu.lexicon import build_lexicon, read_data


@pytest.mark.parametrize(
    ("reply", "expect", "size", "color", "shape"),
    [
        ("it's big", "size", "large", None, None),
        ("Small.", "size", "small", None, None),
        ("tiny", "size", "small", None, None),
        ("it's the biggest one", "size", "large", None, None),
        ("medium sized", "size", "medium", None, None),
        ("a big red circle", "object", "large", "red", "circle"),
        ("the small blue star", None, "small", "blue", "star"),
    ],
)
def test_sizes_are_labels_of_the_size_feature(
    parser: Parser, reply: str, expect: str | None, size: str, color: str | None, shape: str | None
) -> None:
    parse = parser.parse(reply, expect)
    assert parse.intent == "answer"
    assert parse.label("size") == size
    assert (parse.color, parse.shape) == (color, shape)
    # The object label stays SPEC's "<color> <shape>": the size is a feature of its own.
    assert parse.object == (f"{color} {shape}" if color and shape else None)


def test_a_size_question_is_read_from_the_question_text(parser: Parser) -> None:
    parse = parser.parse("big", question="What is the size of the red circle?")
    assert parse.features == (("size", "large"),)
    # The question's own labels are landmarks or the target, never its size.
    parse = parser.parse("a red circle", question="What is the size of the red circle?")
    assert parse.label("size") is None and parse.color is None


def test_no_open_vocabulary_for_a_closed_feature(parser: Parser) -> None:
    # "blobby" could be a new color or shape elsewhere; a size is one of the lexicon's.
    parse = parser.parse("blobby", "size")
    assert not parse.has_label


def test_sizes_of_landmarks_and_of_the_conversation_are_not_labels(parser: Parser) -> None:
    parse = parser.parse("the one below the big star is red", "color")
    assert parse.color == "red" and parse.label("size") is None
    assert parse.echoes.get("size") == ("large",)
    assert parser.parse("my screen is too small", "color").intent == "none"
    negated = parser.parse("not big, small", "size")
    assert negated.label("size") == "small" and negated.negated.get("size") == ("large",)


def test_every_parse_lists_every_feature_of_the_lexicon(parser: Parser) -> None:
    for reply in ("red", "it's big", "which one?", ""):
        doc = parser.parse(reply).to_json()
        assert list(doc)[:5] == ["intent", "color", "shape", "size", "object"]
        json.dumps(doc)
    assert expects() == ("object", "color", "shape", "size")


def test_a_feature_table_with_a_reserved_name_is_refused() -> None:
    data = read_data("lexicon")
    data["features"] = {"object": {"big": []}}
    with pytest.raises(ValueError, match=r"features\.object"):
        build_lexicon(data)
