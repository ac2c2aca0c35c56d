"""Replies as people write them: each failure reported against the parser is a test here.

Strong negation, echoes of the question, open vocabulary that was too eager,
cue lists that were too literal, everyday shape names, typos, an answer given
with a clarification, and the yes/no replies to a confirmation question.
"""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.chat.cli import main
from curiobot.nlu import Parser, load_parser

BELOW_CROSS = "What is the color of the object below the cross?"
CONFIRM_RED = "Earlier I learned that this color is blue. Is it red?"


def labels(parser: Parser, text: str, expect: str | None, question: str | None = None):
    result = parser.parse(text, expect, question=question)
    return result.intent, result.color, result.shape, result.object


# --------------------------------------------------------------------------- negation


@pytest.mark.parametrize(
    ("text", "negated"),
    [
        ("definitely not blue or green", ("blue", "green")),
        ("definitely not red", ("red",)),
        ("absolutely not blue", ("blue",)),
        ("of course not green", ("green",)),
        ("certainly not pink or orange", ("pink", "orange")),
        ("surely not yellow", ("yellow",)),
        ("by no means brown", ("brown",)),
    ],
)
def test_strong_negation_rejects_every_label_it_governs(
    parser: Parser, text: str, negated: tuple[str, ...]
) -> None:
    result = parser.parse(text, "color")
    assert result.intent == "deny"
    assert result.color is None and not result.has_label
    assert result.negated.color == negated
    assert result.rejected == negated
    assert result.polarity == "no"


def test_negation_ends_at_the_comma_and_the_answer_stands(parser: Parser) -> None:
    result = parser.parse("not red, orange", "color")
    assert (result.intent, result.color) == ("answer", "orange")
    assert result.negated.color == ("red",)


def test_a_negated_color_and_shape_are_one_negated_object(parser: Parser) -> None:
    result = parser.parse("not a red circle, a red oval", "object")
    assert result.object == "red oval"
    assert result.negated.object == ("red circle",)
    assert result.negated.color == () and result.negated.shape == ()


def test_a_label_negated_after_it_was_said_is_taken_back(parser: Parser) -> None:
    result = parser.parse("red? no, definitely not red", "color")
    assert result.color is None and result.intent == "deny"
    assert result.negated.color == ("red",)


def test_not_sure_is_a_dont_know_and_negates_nothing(parser: Parser) -> None:
    result = parser.parse("not sure, maybe red", "color")
    assert (result.intent, result.color, result.hedged) == ("answer", "red", True)
    assert not result.negated


NEGATING_LEADS = ["not", "definitely not", "absolutely not", "of course not", "certainly not",
                  "surely not", "it's not", "it isn't", "I don't think it's", "never",
                  "well, definitely not", "it's definitely not", "by no means"]  # fmt: skip
COLORS = ["red", "blue", "green", "yellow", "pink", "orange", "brown", "grey", "purple", "teal"]
SHAPES = ["circle", "star", "heart", "square", "triangle", "cross", "oval", "moon"]


@st.composite
def negated_replies(draw: st.DrawFn) -> tuple[str, str, set[str], set[str]]:
    """(reply, expect, negated labels, labels that may be learned)."""
    kind = draw(st.sampled_from(["color", "shape"]))
    pool = COLORS if kind == "color" else SHAPES
    negated = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=3, unique=True))
    article = "a " if kind == "shape" else ""
    joiner = draw(st.sampled_from([" or ", " nor ", " or even ", ", or "]))
    text = draw(st.sampled_from(NEGATING_LEADS)) + " " + joiner.join(article + n for n in negated)
    text += draw(st.sampled_from(["", "!", ".", " at all", "!!"]))
    allowed: set[str] = set()
    rest = [x for x in pool if x not in negated]
    if draw(st.booleans()) and rest:
        answer = draw(st.sampled_from(rest))
        text += draw(st.sampled_from([", it's ", ". It's ", " but ", ", more like ", "; "]))
        text += article + answer
        allowed.add(answer)
    if draw(st.booleans()):
        text = draw(st.sampled_from(["hmm ", "well, ", "um, ", "nope, ", "no, "])) + text
    return text, kind, set(negated), allowed


@settings(max_examples=300, deadline=None)
@given(case=negated_replies(), with_question=st.booleans())
def test_a_negated_label_is_never_learned(
    case: tuple[str, str, set[str], set[str]], with_question: bool
) -> None:
    text, kind, negated, allowed = case
    question = f"What is the {kind} of the object in the center of the scene?"
    result = load_parser().parse(text, kind, question=question if with_question else None)
    learned = {result.color, result.shape, result.object} - {None}
    assert not learned & negated, (text, result)
    assert not set(result.unconfirmed.flat()) & negated
    assert learned <= allowed, (text, result)
    assert set(getattr(result.negated, kind)) == negated, (text, result)


# --------------------------------------------------------------------------- echoes


@pytest.mark.parametrize("question", [BELOW_CROSS, None])
def test_the_landmark_of_a_relation_is_not_the_target(parser: Parser, question) -> None:
    text = "the color of the object below the cross is red"
    assert labels(parser, text, "color", question) == ("answer", "red", None, None)
    assert parser.parse(text, "color", question=question).echoes.shape == ("cross",)


@pytest.mark.parametrize(
    ("text", "expect", "want"),
    [
        ("the object left of the blue circle is a star", "shape", (None, "star")),
        ("the one next to the star is red", "color", ("red", None)),
        ("the object below and to the right of the heart is pink", "color", ("pink", None)),
        ("the object closest to the moon is a hexagon", "shape", (None, "hexagon")),
        ("the object between the star and the red cross is brown", "color", ("brown", None)),
        ("the one in the top left corner is grey", "color", ("grey", None)),
        ("a pink star next to a blue circle", "object", ("pink", "star")),
        ("it's bigger than the star, and green", "color", ("green", None)),
    ],
)
def test_relational_phrases_describe_landmarks(
    parser: Parser, text: str, expect: str, want: tuple[str | None, str | None]
) -> None:
    result = parser.parse(text, expect)
    assert (result.intent, result.color, result.shape) == ("answer", *want), result


def test_the_question_names_its_own_echoes(parser: Parser) -> None:
    # Without the question, "red cross" is a red cross; with it, cross is the landmark.
    assert labels(parser, "red cross", "color") == ("answer", "red", "cross", "red cross")
    assert labels(parser, "red cross", "color", BELOW_CROSS) == ("answer", "red", None, None)
    # The question's type sets the expectation when none is given.
    assert parser.parse("chartreuse", None, question=BELOW_CROSS).color == "chartreuse"
    # A label of the type asked is the answer, even if the question holds it too.
    q = "What is the shape of the object below the star?"
    assert labels(parser, "a star", "shape", q) == ("answer", None, "star", None)


def test_superlatives_and_ordinals_keep_the_head(parser: Parser) -> None:
    # "the leftmost circle" is the target itself, not a landmark
    assert labels(parser, "the leftmost circle is red", "color")[1:3] == ("red", "circle")
    q = "What is the color of the second circle from the left?"
    assert labels(parser, "the second circle from the left is red", "color", q)[1:3] == (
        "red",
        None,
    )


# --------------------------------------------------------------------------- open vocabulary


@pytest.mark.parametrize(
    "text", ["good question", "fair enough", "no worries", "the screen", "tough one", "question"]
)
@pytest.mark.parametrize("expect", ["color", "shape", "object"])
def test_remarks_are_never_new_labels(parser: Parser, text: str, expect: str) -> None:
    result = parser.parse(text, expect)
    assert not result.has_label and not result.needs_question, result
    assert result.intent in ("none", "dont_know")


def test_round_is_a_circle_not_a_new_shape(parser: Parser) -> None:
    assert labels(parser, "it's round", "shape") == ("answer", None, "circle", None)
    assert parser.parse("it's round", "shape").new_words == ()


@pytest.mark.parametrize(
    ("text", "expect", "color", "obj"),
    [
        ("chartreuse", "color", "chartreuse", None),
        ("puce", "color", "puce", None),
        ("it's burnt orange", "color", "burnt orange", None),
        ("a dusty rose star", "object", "dusty rose", "dusty rose star"),
        ("it's a mug", "object", None, "mug"),
        ("vermilion", "color", "vermilion", None),
    ],
)
def test_real_open_vocabulary_still_works(
    parser: Parser, text: str, expect: str, color: str | None, obj: str | None
) -> None:
    result = parser.parse(text, expect)
    assert (result.intent, result.color) == ("answer", color)
    assert result.object == obj
    assert (color or obj.split()[-1]) in " ".join(result.new_words)  # type: ignore[union-attr]


def test_a_novel_word_is_to_be_confirmed_not_learned(parser: Parser) -> None:
    result = parser.parse("blorange", "color")
    assert (result.intent, result.color, result.has_label) == ("answer", None, False)
    assert result.unconfirmed.color == ("blorange",)
    assert result.needs_question and result.new_words == ()
    star = parser.parse("a blorange star", "object")
    assert (star.shape, star.color, star.object) == ("star", None, None)
    assert star.unconfirmed.color == ("blorange",)
    assert parser.parse("it's a flurbo", "shape").unconfirmed.shape == ("flurbo",)


@pytest.mark.parametrize("word", ["shiny", "fair", "tough", "squiggle", "screen"])
def test_english_words_that_name_no_color_are_no_color(parser: Parser, word: str) -> None:
    result = parser.parse(word, "color")
    assert result.color is None and not result.unconfirmed


# --------------------------------------------------------------------------- cues


@pytest.mark.parametrize(
    ("text", "intent"),
    [
        ("couldn't tell you", "dont_know"),
        ("I really couldn't say", "dont_know"),
        ("can't honestly tell", "dont_know"),
        ("what am I supposed to say?", "help"),
        ("what are we meant to do", "help"),
        ("I'm colorblind, sorry", "dont_know"),
        ("I am color blind", "dont_know"),
        ("the one in the centre?", "clarify"),
        ("the red one on the left?", "clarify"),
        ("gotta run", "quit"),
    ],
)
def test_cues_match_rewordings(parser: Parser, text: str, intent: str) -> None:
    assert parser.parse(text, "color").intent == intent


def test_i_cannot_see_it_stays_none(parser: Parser) -> None:
    # The simulated human says it when nothing fits the question: not a don't-know.
    assert parser.parse("I can't see it", "shape").intent == "none"


# --------------------------------------------------------------------------- shape names


@pytest.mark.parametrize(
    ("text", "shape"),
    [("round", "circle"), ("a ball", "circle"), ("plus sign", "cross"),
     ("an egg shape", "oval")],
)  # fmt: skip
def test_everyday_shape_names_map_where_a_reader_agrees(
    parser: Parser, text: str, shape: str
) -> None:
    assert labels(parser, text, "shape") == ("answer", None, shape, None)


@pytest.mark.parametrize(
    ("text", "candidates"),
    [("a diamond", ("parallelogram", "square")), ("a box", ("rectangle", "square"))],
)
def test_ambiguous_shape_names_ask(parser: Parser, text: str, candidates: tuple[str, ...]) -> None:
    result = parser.parse(text, "shape")
    assert (result.intent, result.shape) == ("answer", None)
    assert result.choices.shape == candidates and result.needs_question
    colored = parser.parse(f"a blue {text.split()[-1]}", "object")
    assert (colored.color, colored.shape, colored.object) == ("blue", None, None)
    assert colored.choices.shape == candidates


def test_a_named_shape_after_an_ambiguous_one_settles_it(parser: Parser) -> None:
    result = parser.parse("a diamond, I mean a square", "shape")
    assert result.shape == "square" and not result.choices


# --------------------------------------------------------------------------- typos


@pytest.mark.parametrize(
    ("text", "color", "shape"),
    [("rde circle", "red", "circle"), ("tna star", "tan", "star"),
     ("yellow hart", "yellow", "heart"), ("a brown hart", "brown", "heart"),
     ("bleu moon", "blue", "moon"), ("blew star", "blue", "star"),
     ("orang pentagon", "orange", "pentagon")],
)  # fmt: skip
def test_typos_are_fixed_where_the_slot_leaves_one_reading(
    parser: Parser, text: str, color: str, shape: str
) -> None:
    assert labels(parser, text, "object") == ("answer", color, shape, f"{color} {shape}")


def test_lone_english_words_near_a_label_are_not_fixed_or_learned(parser: Parser) -> None:
    assert labels(parser, "stay", "shape") == ("none", None, None, None)
    assert labels(parser, "hart", "shape") == ("none", None, None, None)
    assert parser.parse("rde", "color").color == "red"  # not a word: a typo
    assert parser.parse("bleu", "color").color == "blue"


# --------------------------------------------------------------------------- repair


def test_an_answer_with_a_clarification_is_an_answer(parser: Parser) -> None:
    text = "oh, you mean the blue one: a blue trapezoid"
    assert labels(parser, text, "object") == ("answer", "blue", "trapezoid", "blue trapezoid")
    assert parser.parse("oh, you mean the blue one", "object").intent == "clarify"
    assert parser.parse("which one? the red or the blue?", "object").intent == "clarify"


@pytest.mark.parametrize(
    ("text", "intent", "color", "polarity"),
    [
        ("yes", "affirm", None, "yes"),
        ("yep, red", "answer", "red", "yes"),
        ("no, it's blue", "answer", "blue", "no"),
        ("no", "deny", None, "no"),
        ("definitely not", "deny", None, "no"),
        ("it's blue", "answer", "blue", None),
    ],
)
def test_yes_no_confirmations(
    parser: Parser, text: str, intent: str, color: str | None, polarity: str | None
) -> None:
    result = parser.parse(text, "color", question=CONFIRM_RED)
    assert (result.intent, result.color, result.polarity) == (intent, color, polarity)


# --------------------------------------------------------------------------- CLI


def test_cli_takes_the_question(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["parse", "red cross", "--question", BELOW_CROSS]) == 0
    got = json.loads(capsys.readouterr().out)
    assert (got["intent"], got["color"], got["shape"], got["object"]) == (
        "answer", "red", None, None,
    )  # fmt: skip
    assert got["echoes"]["shape"] == ["cross"]
    assert set(got) >= {"negated", "unconfirmed", "choices", "echoes", "polarity"}


def test_bad_question_argument_is_an_error(parser: Parser) -> None:
    with pytest.raises(TypeError):
        parser.parse("red", "color", question=3)  # type: ignore[arg-type]


def test_a_clause_about_the_questions_landmark_describes_it(parser: Parser) -> None:
    q = "What is the color of the star to the left of the circle?"
    assert labels(parser, "red, and the circle is blue", "color", q)[:2] == ("answer", "red")
    alone = parser.parse("the circle is blue", "color", question=q)
    assert (alone.intent, alone.color) == ("answer", None)  # a claim, about the landmark
    assert [(c.referent, c.features) for c in alone.claims] == [("landmark", (("color", "blue"),))]
    below = "What is the color of the object below the star?"
    text = "the star is above it and it's green"
    assert labels(parser, text, "color", below)[:2] == ("answer", "green")
    heart = "What is the label of the object to the right of the red heart?"
    assert labels(parser, "a green star", "object", heart)[3] == "green star"
    assert not parser.parse("a red heart", "object", question=heart).has_label


@pytest.mark.parametrize(
    ("text", "intent", "polarity"),
    [("it is", "affirm", "yes"), ("it's not", "deny", "no"), ("it isn't", "deny", "no"),
     ("anything but red", "deny", "no")],
)  # fmt: skip
def test_bare_assertions_answer_a_yes_no_question(
    parser: Parser, text: str, intent: str, polarity: str
) -> None:
    result = parser.parse(text, "color", question=CONFIRM_RED)
    assert (result.intent, result.polarity, result.color) == (intent, polarity, None)


@pytest.mark.parametrize(
    ("text", "shape"),
    [("six sided", "hexagon"), ("the eight-sided one", "octagon"), ("five sided", "pentagon")],
)
def test_sided_names_are_polygons(parser: Parser, text: str, shape: str) -> None:
    assert parser.parse(text, "shape").shape == shape
