"""A reply is a set of claims, each about one referent: only the target's change the target.

The property test builds replies from parts (an answer about the target, a
negated label, an echo of the question's landmark, a second object, a
correction of the last answer, chit-chat), plays them through the real
conversation, parser and engine, and says "yes" to every check the robot
asks, the most agreeable person there is.
Whatever the parts say of other referents, the target's labels end as they
were or as the target's own part said. The scene has a color and a shape
instance per object, so that no label reaches the target through an instance
it shares with another object (which is perception, not a misread reply).

The --verify tests run the commands and repairs that crashed under the
verifying engine: /skip, /point, and "which one?", under both readings.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curiobot.chat.batch.verify import VerifyingEngine
from curiobot.chat.conversation import Conversation, Policy, Robot
from curiobot.chat.messages import Reply
from curiobot.chat.session import ChatOptions, knowledge_base, load_scene_for_chat
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.nlu import load_parser
from curiobot.scenes.model import PerceivedObject, PerceivedScene
from curiobot.scenes.perception import canonical_color_value, canonical_shape_descriptor

COLORS = ("blue", "brown", "grey", "green", "orange", "pink", "red", "yellow", "black")
SHAPES = ("circle", "cross", "heart", "hexagon", "moon", "octagon", "star", "trapezoid", "triangle")
#: The cells of the grid, as a reply names them.
PLACES = (
    "top left", "top center", "top right", "center left", "center", "center right",
    "bottom left", "bottom center", "bottom right",
)  # fmt: skip


#: Three objects in the top left cell, three in the center, three in the bottom right:
#: a cell alone names none of them, so questions use landmarks.
_XY = (
    (60, 50), (150, 60), (100, 130), (270, 200), (370, 190), (320, 280),
    (480, 360), (580, 350), (530, 440),
)  # fmt: skip


#: One object in the middle of each cell: a cell's name names it.
_GRID = tuple((int(640 * (k % 3 + 0.5) / 3), int(480 * (k // 3 + 0.5) / 3)) for k in range(9))


@cache
def _scene(layout: tuple[tuple[int, int], ...] = _GRID) -> PerceivedScene:
    """Nine objects, each of its own color and shape, where `layout` puts them."""
    objects = [
        PerceivedObject(
            id=k,
            x=float(x),
            y=float(y),
            color_value=canonical_color_value(COLORS[k]),
            shape_descriptor=canonical_shape_descriptor(SHAPES[k]),
            color_instance=k,
            shape_instance=k,
            area=2000.0,
        )
        for k, (x, y) in enumerate(layout)
    ]
    return PerceivedScene(width=640, height=480, objects=tuple(objects))


def _cell(layout: tuple[tuple[int, int], ...], oid: int) -> str:
    """The grid cell an object lies in, as a reply names it ("top left")."""
    x, y = layout[oid]
    return PLACES[min(2, int(3 * y / 480)) * 3 + min(2, int(3 * x / 640))]


def _conversation(
    knows: str = "", layout: tuple[tuple[int, int], ...] = _GRID
) -> tuple[Conversation, KnowledgeBase]:
    kb = KnowledgeBase.from_scene(_scene(layout), knows=knows)
    engine = Engine(kb, "proposed", seed=0, reading="human")
    return Conversation(Robot(engine, load_parser()), [], Policy(point=True)), kb


def _labels(kb: KnowledgeBase, oid: int) -> tuple[str | None, ...]:
    return (kb.feature_label(oid, "color"), kb.feature_label(oid, "shape"), kb.label_of(oid))


@dataclass(frozen=True)
class _Part:
    """A piece of a reply: `kind` says what it is about, `text` has {c} and {s} slots."""

    kind: str
    text: str


_TARGET_PARTS = st.sampled_from(["", "a {c} {s}", "it's {c}", "a {s}", "{c}", "I think a {c} {s}"])
_OTHER_PARTS = st.sampled_from(
    [
        _Part("negated", "not {c}"),
        _Part("negated", "definitely not a {s}"),
        _Part("beside", "and the one beside it is {c}"),
        _Part("above", "and above it there's a {c} {s}"),
        _Part("below", "the one below it is a {s}"),
        _Part("previous", "no wait, the last one was {c}"),
        _Part("previous", "and the previous one is a {s}"),
        _Part("plural", "the other ones are {c}"),
        _Part("place", "{place} is a {c} {s}"),
        _Part("person", "my favourite colour is {c}"),
        _Part("person", "I love {s}s"),
        _Part("person", "I'm wearing a {c} shirt today"),
        _Part("chat", "this is kind of fun"),
        _Part("landmark", "next to the {landmark}"),
        _Part("landmark", "the one left of the {landmark} I mean"),
    ]
)


@settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    warmup=st.integers(1, 6),
    target=_TARGET_PARTS,
    target_labels=st.tuples(st.sampled_from(COLORS[:-1]), st.sampled_from(SHAPES)),
    others=st.lists(
        st.tuples(_OTHER_PARTS, st.sampled_from(COLORS[:-1]), st.sampled_from(SHAPES)),
        min_size=1,
        max_size=3,
    ),
    layout=st.sampled_from([_GRID, _XY]),
)
def test_claims_about_other_referents_never_change_the_target(
    warmup: int,
    target: str,
    target_labels: tuple[str, str],
    others: list[tuple[_Part, str, str]],
    layout: tuple[tuple[int, int], ...],
) -> None:
    conversation, kb = _conversation(layout=layout)
    conversation.start()
    # True answers first, so that "the last one" names an object and later questions
    # name landmarks ("What is the label of the object below the red star?").
    for _ in range(warmup):
        asked = conversation.pending
        if asked is None:
            return
        k = asked.query.target
        _answer_all(conversation, f"a {COLORS[k]} {SHAPES[k]}")
    pending = conversation.pending
    if pending is None:
        return
    oid = pending.query.target
    before = _labels(kb, oid)
    c, s = target_labels
    parts = [target.format(c=c, s=s)] if target else []
    here = _cell(layout, oid)
    landmark = _landmark_words(kb, pending.query)
    for part, c2, s2 in others:
        place = next(p for p in PLACES if p != here and p[0] != here[0])  # never its cell
        if part.kind == "landmark" and landmark is None:
            continue  # the question names no landmark to echo
        parts.append(part.text.format(c=c2, s=s2, place=place, landmark=landmark))
    reply = ", ".join(p for p in parts if p)
    _answer_all(conversation, reply)
    after = _labels(kb, oid)
    said_color = c if "{c}" in target else None
    said_shape = s if "{s}" in target else None
    allowed_color = {before[0], said_color}
    allowed_shape = {before[1], said_shape}
    assert after[0] in allowed_color, (reply, before, after)
    assert after[1] in allowed_shape, (reply, before, after)
    if after[2] is not None and before[2] is None:
        assert after[2] == f"{after[0]} {after[1]}", (reply, after)


def _landmark_words(kb: KnowledgeBase, query: object) -> str | None:
    """The words the question uses for its first landmark ("red heart"), if it has one."""
    local = query.context.local  # type: ignore[attr-defined]
    if not local:
        return None
    labels = dict(local[0].neighbor)
    words = [labels[k] for k in ("color", "shape") if k in labels] or [labels.get("object", "")]
    if "shape" not in labels and "object" not in labels:
        words.append("object")
    return " ".join(w for w in words if w)


def _answer_all(conversation: Conversation, reply: str) -> list[str]:
    """Say a reply, then "yes" to every check the robot asks about it."""
    lines = [line.text for line in conversation.receive(Reply(reply))]
    for _ in range(6):
        if conversation.done or not lines or not _is_check(lines[-1]):
            break
        lines = [line.text for line in conversation.receive(Reply("yes"))]
    return lines


def _is_check(line: str) -> bool:
    return line.endswith("?") and not line.startswith("What is the")


# --------------------------------------------------------------------------- the referents


def test_a_second_object_described_by_its_place_is_learned_for_that_object() -> None:
    conversation, kb = _conversation(knows="")
    conversation.start()
    pending = conversation.pending
    assert pending is not None
    oid = pending.query.target
    other = next(k for k in range(9) if PLACES[k][0] != PLACES[oid][0])
    truth = f"a {COLORS[oid]} {SHAPES[oid]}"
    lines = _answer_all(conversation, f"{truth}, and {PLACES[other]} is a {SHAPES[other]}")
    assert lines[0].startswith(f"Learned: {COLORS[oid]} {SHAPES[oid]}")
    said = f'I also learned that the object you called "{PLACES[other]}" is a {SHAPES[other]}.'
    assert lines[1] == said
    assert kb.feature_label(other, "shape") == SHAPES[other]
    assert kb.feature_label(other, "color") is None  # nothing said of its color


def test_a_reply_about_another_object_only_asks_the_question_again() -> None:
    conversation, kb = _conversation(knows="")
    conversation.start()
    pending = conversation.pending
    assert pending is not None
    oid, question = pending.query.target, pending.query.text
    other = next(k for k in range(9) if PLACES[k][0] != PLACES[oid][0])
    lines = _answer_all(conversation, f"{PLACES[other]} is a {COLORS[other]} {SHAPES[other]}")
    assert lines[-1] == question  # the same question again
    assert _labels(kb, oid)[:2] == (None, None) or COLORS[oid] == "black"
    assert kb.label_of(other) == f"{COLORS[other]} {SHAPES[other]}"
    outcomes = [r.outcome for r in conversation.records]
    assert outcomes == ["redirected"]


def test_a_claim_that_names_no_single_object_is_left_out_and_said() -> None:
    conversation, kb = _conversation(knows="")
    conversation.start()
    lines = _answer_all(conversation, "I don't know, but the other ones are red")
    assert any("I can't tell which object that is" in line for line in lines), lines
    assert "red" not in kb.known_labels()


def test_undo_takes_a_reply_back_whole() -> None:
    """An answer and what it taught of another object are one step for /undo."""
    conversation, kb = _conversation(knows="")
    conversation.start()
    pending = conversation.pending
    assert pending is not None
    oid = pending.query.target
    other = next(k for k in range(9) if PLACES[k][0] != PLACES[oid][0])
    _answer_all(conversation, f"a {COLORS[oid]} {SHAPES[oid]}, and {PLACES[other]} is a heart")
    assert kb.feature_label(other, "shape") is not None
    conversation.receive(Reply("/undo"))
    assert kb.feature_label(other, "shape") is None
    assert kb.feature_label(oid, "shape") is None


# --------------------------------------------------------------------------- --verify


@cache
def _scene12(semantics: str) -> object:
    return load_scene_for_chat(ChatOptions(scene="scene12", semantics=semantics))


def _verifying(semantics: str) -> Conversation:
    options = ChatOptions(scene="scene12", semantics=semantics, verify=True)
    kb = knowledge_base(_scene12(semantics).perceived, options, None)  # type: ignore[attr-defined]
    engine = VerifyingEngine(Engine(kb, "proposed", seed=0, reading=semantics))
    robot = Robot(engine, load_parser())  # type: ignore[arg-type]
    return Conversation(robot, [], Policy(point=True))


@pytest.mark.parametrize("semantics", ["human", "paper"])
def test_verify_survives_skip_point_and_which_one(semantics: str) -> None:
    conversation = _verifying(semantics)
    conversation.start()
    said = [line.text for line in conversation.receive(Reply("a red octagon"))]
    assert said[0].startswith("Learned: red octagon")
    assert said[-1].startswith("Is the ")  # the verification question
    said = [line.text for line in conversation.receive(Reply("yes"))]
    assert said[0] == "Thanks, that confirms it."
    skipped = [line.text for line in conversation.receive(Reply("/skip"))]
    assert skipped[0] == "Skipped; let's look at another object."
    assert skipped[-1].startswith("What is the ")
    pointed = conversation.receive(Reply("/point"))
    assert [line.kind for line in pointed] == ["point"]
    for _ in range(2):
        lines = conversation.receive(Reply("which one?"))
        assert lines[0].text == "OK, that question was not clear enough."
    assert not conversation.done
    assert conversation.pending is not None
    assert any(r.outcome == "skipped" for r in conversation.records)
    assert sum(r.outcome == "ambiguous" for r in conversation.records) == 2


@pytest.mark.parametrize("semantics", ["human", "paper"])
def test_verify_points_after_which_one_when_words_fail(semantics: str) -> None:
    conversation = _verifying(semantics)
    conversation.start()
    lines = []
    for _ in range(4):
        lines = [(line.kind, line.text) for line in conversation.receive(Reply("which one?"))]
        if any(kind == "point" for kind, _ in lines):
            break
    assert ("question", "What is the label of the object I marked?") in lines
    pending = conversation.pending
    assert pending is not None and pending.query.kind == "pointed"


def test_the_wrapper_hands_on_what_it_does_not_change() -> None:
    options = ChatOptions(scene="scene12", semantics="human")
    kb = knowledge_base(_scene12("human").perceived, options, None)  # type: ignore[attr-defined]
    inner = Engine(kb, "proposed", seed=0, reading="human")
    wrapper = VerifyingEngine(inner)
    assert wrapper.reading == "human" and wrapper.strategy_name == "proposed"
    assert wrapper.max_questions == inner.max_questions
    assert wrapper.indescribable() == inner.indescribable()
    with pytest.raises(AttributeError):
        _ = wrapper.no_such_thing  # type: ignore[attr-defined]


def test_a_correction_that_changes_the_question_asks_about_the_object_in_other_words() -> None:
    """The red octagon corrected to blue makes "the blue object" fit more objects than
    the blue circle: the robot asks about its object again in words that still fit,
    and points at nothing."""
    options = ChatOptions(scene="scene12", semantics="human")
    kb = knowledge_base(_scene12("human").perceived, options, None)  # type: ignore[attr-defined]
    conversation = Conversation(
        Robot(Engine(kb, "proposed", seed=0, reading="human"), load_parser()),
        [],
        Policy(point=True),
    )
    conversation.start()
    conversation.receive(Reply("a red octagon"))
    pending = conversation.pending
    question = "What is the label of the object closest to the blue object?"
    assert pending is not None and pending.query.text == question
    conversation.receive(Reply("no, the last one was blue"))
    lines = conversation.receive(Reply("yes"))
    assert [line.kind for line in lines] == ["learned", "question"]
    assert lines[0].text.startswith("Changed: the red octagon is a blue octagon now")
    again = conversation.pending
    assert again is not None and again.query.target == pending.query.target
    assert again.query.text != pending.query.text and "marked" not in again.query.text
    assert [r.outcome for r in conversation.records[-2:]] == ["redirected", "confirmed"]
