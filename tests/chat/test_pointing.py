"""Pointing as repair: the robot marks an object when words fail, and asks about it.

Driven in process through the conversation loop, with a human who answers
ordinary questions with the simulated human's words and a pointed question
("the object I marked") from the ground truth of the marked object, as a
person looking at the marked picture would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curiobot.chat.conversation import Conversation, Policy, Robot
from curiobot.chat.messages import Pointing, Reply, RobotLine
from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import DEFAULT_PANEL
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.scenes.bundled import PAPER_KNOWS, load_bundled
from curiobot.scenes.model import Scene, load_scene
from curiobot.scenes.perception import match_truth, perceive
from curiobot.scenes.render import render

DENSE = Path(__file__).parent / "data" / "dense20.json"


class _Looker:
    """Answers what it is asked; a pointed question from the truth of the marked object."""

    def __init__(self, truth: Scene, to_truth: dict[int, int], oracle: Oracle) -> None:
        self.truth, self.to_truth, self.oracle = truth, to_truth, oracle
        self.conversation: Conversation | None = None
        self.question = ""
        self.marked: list[int] = []

    def observe(self, line: RobotLine) -> None:
        if line.kind == "question":
            self.question = line.text
        if isinstance(line.view, Pointing):
            self.marked.append(line.view.target)

    def act(self) -> Reply | None:
        assert self.conversation is not None
        pending = self.conversation.pending
        assert pending is not None
        if pending.query.kind == "pointed":
            # The marked object, as the person sees it in the picture.
            t = self.truth.object(self.to_truth[self.marked[-1]])
            return Reply(f"{t.color} {t.shape}")
        return Reply(self.oracle.answer(self.question).text)


def _run(truth: Scene, *, point: bool, knows: str = PAPER_KNOWS) -> tuple[Conversation, _Looker]:
    perceived = perceive(render(truth))
    kb = KnowledgeBase.from_scene(perceived, knows=knows)
    engine = Engine(kb, "proposed", seed=truth.seed or 0, reading="human")
    oracle = Oracle(truth, np.random.default_rng(11), panel=DEFAULT_PANEL)
    human = _Looker(truth, match_truth(perceived, truth), oracle)
    conversation = Conversation(Robot(engine), [], Policy(point=point))
    human.conversation = conversation
    conversation.run(human)
    return conversation, human


def test_pointing_names_the_objects_no_clear_question_can() -> None:
    truth = load_scene(DENSE)
    assert isinstance(truth, Scene)
    without, _ = _run(truth, point=False)
    assert without.engine.indescribable()  # words alone leave objects unnamed
    with_pointing, human = _run(truth, point=True)
    assert with_pointing.summary is not None and with_pointing.summary.complete
    pointed = [r for r in with_pointing.records if r.pointed is not None]
    assert pointed and {r.pointed for r in pointed} == {"indescribable"}
    assert [r.selection.query.target for r in pointed] == human.marked
    assert all(r.selection.query.text == "What is the label of the object I marked?"
               for r in pointed)  # fmt: skip
    # Each pointed question is a question posed, and the summary counts them (the rows
    # of checks, a hedged answer's confirmation, are no questions).
    asked = [r for r in with_pointing.records if r.check is None]
    assert with_pointing.summary.questions == len(asked)
    assert with_pointing.summary.pointed == len(pointed)
    kb = with_pointing.engine.kb
    to_truth = match_truth(perceive(render(truth)), truth)
    for oid, tid in to_truth.items():
        t = truth.object(tid)
        assert kb.label_of(oid) == f"{t.color} {t.shape}"


class _Scripted:
    def __init__(self, replies: list[str]) -> None:
        self.replies = list(replies)
        self.lines: list[RobotLine] = []

    def observe(self, line: RobotLine) -> None:
        self.lines.append(line)

    def act(self) -> Reply | None:
        return Reply(self.replies.pop(0)) if self.replies else None


def _scripted(replies: list[str], *, point: bool = True) -> tuple[Conversation, _Scripted]:
    truth = load_bundled("scene12")
    kb = KnowledgeBase.from_scene(perceive(render(truth)), knows=PAPER_KNOWS)
    engine = Engine(kb, "proposed", seed=0, reading="paper")
    conversation = Conversation(Robot(engine), [], Policy(point=point))
    human = _Scripted(replies)
    conversation.run(human)
    return conversation, human


def test_a_second_which_one_about_one_object_points_at_it() -> None:
    conversation, human = _scripted(["which one?", "which one?", "red octagon"])
    kinds = [line.kind for line in human.lines]
    assert kinds.count("point") == 1
    point = next(line for line in human.lines if line.kind == "point")
    first, second, third = conversation.records[:3]
    assert first.selection.query.target == second.selection.query.target  # re-asked
    assert isinstance(point.view, Pointing) and point.view.why == "which_one"
    assert third.pointed == "which_one" and third.outcome == "answered"
    assert third.selection.query.target == first.selection.query.target == point.view.target
    assert conversation.summary is not None and conversation.summary.pointed == 1


def test_no_point_and_batch_policy_never_point() -> None:
    conversation, human = _scripted(["which one?", "which one?", "which one?"], point=False)
    assert not [line for line in human.lines if line.kind == "point"]
    assert all(r.pointed is None for r in conversation.records)
    assert Policy().point is False  # the default, batch's


def test_slash_point_marks_the_pending_question_and_it_still_stands() -> None:
    conversation, human = _scripted(["/point", "red octagon"])
    point = next(line for line in human.lines if line.kind == "point")
    assert isinstance(point.view, Pointing) and point.view.why == "asked"
    first = conversation.records[0]
    assert first.outcome == "answered" and first.pointed == "asked"
    assert point.view.target == first.selection.query.target
    assert conversation.summary is not None and conversation.summary.pointed == 1


# In these scenes the best question after a skipped one is about the same object
# (scene20: object 11 again and again), so /skip must steer away from it.
@pytest.mark.parametrize(("scene", "semantics"), [("scene12", "paper"), ("scene20", "paper")])
def test_skip_asks_about_another_object(scene: str, semantics: str) -> None:
    truth = load_bundled(scene)
    kb = KnowledgeBase.from_scene(perceive(render(truth)), knows=PAPER_KNOWS)
    engine = Engine(kb, "proposed", seed=0, reading=semantics)
    conversation = Conversation(Robot(engine), [], Policy(point=True))
    human = _Scripted(["/skip"] * 5)
    conversation.run(human)
    targets = [r.selection.query.target for r in conversation.records]
    assert [r.outcome for r in conversation.records][:5] == ["skipped"] * 5
    # Every skip moves on to an object not skipped yet (nothing was learned meanwhile).
    assert len(set(targets[:5])) == 5, targets
