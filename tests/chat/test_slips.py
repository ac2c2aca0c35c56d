"""A person who makes the slips and repairs real people make still teaches every label right.

`Slipper` answers the chat's questions from the ground truth, in the simulated
human's words (chat.sim.oracle, which reads each question's text against the
truth), and at turns of its own makes one of the moves people make:

- `correct`: a wrong color for the object asked about, then, at the next
  question, "no, the last one was <its color>", confirmed with "yes";
- `conflict`: the labels of another object, whose color the robot holds as
  another, then "no" when the robot asks about the conflict;
- `hedge_wrong`: an unsure wrong answer ("probably a ..."), then "no";
- `hedge`: an unsure right answer, then "yes";
- `second`: the answer, and the labels of another object named by its place
  in the scene ("..., and <place> is a <color> <shape>"), true of it;
- `chat`: a remark about itself first ("my favourite colour is ..."), then
  the answer;
- `which`: "which one?" to a clear question, then the answer to the next.

Every move happens in each chat; between them it answers plainly. Checks it
did not expect (a hedge of the oracle's own words, a choice) get the true
answer again, as a person repeats what they see. At the end every object's
labels must be the truth's, and the knowledge 100%.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from curiobot.chat.conversation import Conversation, Policy, Robot
from curiobot.chat.messages import Pointing, Reply, RobotLine
from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import DEFAULT_PANEL
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.nlu import load_parser
from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.model import Scene
from curiobot.scenes.perception import match_truth, perceive
from curiobot.scenes.render import render

MOVES = ("correct", "conflict", "hedge_wrong", "hedge", "second", "chat", "which")
ROWS, COLUMNS = ("top", "center", "bottom"), ("left", "center", "right")


@dataclass
class Slipper:
    """A scripted person: the truth, in words, with slips (see the module docstring)."""

    truth: Scene
    to_truth: dict[int, int]
    rng: np.random.Generator
    kb: KnowledgeBase
    oracle: Oracle = field(init=False)
    question: str | None = None
    check: str | None = None
    marked: int | None = None
    #: The reply to give to the robot's next check: "no" after a slip meant to be denied.
    deny_next: bool = False
    #: A correction owed at the next question: "no, the last one was <color>".
    owed: str | None = None
    done: list[str] = field(default_factory=list)
    said: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.oracle = Oracle(self.truth, np.random.default_rng(3), panel=DEFAULT_PANEL)

    def observe(self, line: RobotLine) -> None:
        if line.kind == "question":
            self.question, self.check = line.text, None
            if "the object I marked" not in line.text:
                self.marked = None
        elif line.kind == "check":
            self.check = line.text
        elif line.kind == "hint" and self.check is not None:
            pass  # "Please answer yes or no.": the check stands
        if isinstance(line.view, Pointing):
            self.marked = line.view.target

    def act(self) -> Reply | None:
        reply = self._reply()
        self.said.append(reply)
        return Reply(reply)

    # ---------------------------------------------------------------- replies

    def _reply(self) -> str:
        assert self.question is not None
        if self.check is not None:
            return self._answer_check()
        if self.owed is not None:
            owed, self.owed = self.owed, None
            self.done.append("correct")
            return owed
        target = self._target()
        if target is None:
            return self.oracle.answer(self.question).text  # "which one?" in its own words
        t = self.truth.object(target)
        for move in self._moves():
            reply = self._make(move, target)
            if reply is not None:
                self.done.append(move)
                return reply
        if self.marked is not None:
            return self._said(t, True)  # the marked object, as seen in the picture
        return self.oracle.answer(self.question).text

    def _make(self, move: str, target: int) -> str | None:
        """The reply a move gives to the pending question, or None where it cannot."""
        assert self.question is not None
        t = self.truth.object(target)
        asks_object = self.question.startswith("What is the label of")
        if move == "correct" and asks_object:
            wrong = self._unheld_color(t.color)
            if wrong is not None:
                self.owed = f"no, the last one was {t.color}"
                return f"a {wrong} {t.shape}"
        if move == "conflict":
            other = self._conflicting(target)
            if other is not None:
                self.deny_next = True
                return f"it's a {other.color} {other.shape}"  # type: ignore[attr-defined]
        if move == "hedge_wrong":
            self.deny_next = True
            wrong = next(c for c in ("pink", "orange", "purple") if c != t.color)
            return f"probably {wrong}" if not asks_object else f"probably a {wrong} {t.shape}"
        if move == "hedge":
            return f"I think it's {self._said(t, asks_object)}"
        if move == "second":
            aside = self._aside(target)
            if aside is not None:
                return f"{self._said(t, asks_object)}, and {aside}"
        if move == "chat":
            return "my favourite colour is purple"
        if move == "which" and self.marked is None:
            return "which one?"
        return None

    def _moves(self) -> list[str]:
        """Moves to try on this turn: those not made yet first, in a random order; on
        some turns none (a plain answer)."""
        if self.rng.random() < 0.35:
            return []
        left = [m for m in MOVES if m not in self.done]
        if not left:
            return [MOVES[int(self.rng.integers(len(MOVES)))]] if self.rng.random() < 0.3 else []
        return [left[k] for k in self.rng.permutation(len(left))]

    def _answer_check(self) -> str:
        assert self.check is not None
        if self.deny_next:
            self.deny_next = False
            self.check = None
            return "no"
        if "I asked about before" in self.check:
            self.check = None
            return "yes"  # its own correction, asked back
        # A check it did not set up (the oracle's own hedge, a choice): the truth again.
        target = self._target()
        self.check = None
        if target is None:
            return "yes"
        t = self.truth.object(target)
        return self._said(t, True)

    def _target(self) -> int | None:
        """The truth object the pending question means, as the person reads it."""
        assert self.question is not None
        if "the object I marked" in self.question and self.marked is not None:
            return self.to_truth[self.marked]
        return self.oracle.read(self.question).agreed

    def _said(self, t: object, whole: bool) -> str:
        color, shape = t.color, t.shape  # type: ignore[attr-defined]
        if whole or self.question is None or "label" in self.question:
            return f"a {color} {shape}"
        return color if "color" in self.question else f"a {shape}"

    def _held(self, truth_id: int, feature: str) -> str | None:
        perceived = next(p for p, t in self.to_truth.items() if t == truth_id)
        return self.kb.feature_label(perceived, feature)

    def _unheld_color(self, true: str) -> str | None:
        """A wrong color no instance holds yet (so the slip is learned, then corrected)."""
        held = {self.kb.instance_label(0, k) for k in range(len(self.kb.instance_labels(0)))}
        for color in ("purple", "teal", "maroon", "olive"):
            if color != true and color not in held:
                return color
        return None

    def _conflicting(self, target: int) -> object | None:
        """Another object whose color (or shape) differs from the one the robot holds
        for the target: naming it conflicts."""
        t = self.truth.object(target)
        for feature in ("color", "shape"):
            held = self._held(target, feature)
            if held is None:
                continue
            for o in self.truth.objects:
                label = getattr(o, feature)
                if o.id != target and label not in (held, getattr(t, feature)):
                    return o
        return None

    def _aside(self, target: int) -> str | None:
        """ "<place> is a <color> <shape>" of another object, in words no reader would
        take for a third: the object far ahead of the rest at one end of the scene
        ("the leftmost object"), or alone in a corner cell."""
        width, height = self.truth.width, self.truth.height
        t = self.truth.object(target)
        ends = (("leftmost", 0, 1.0, width), ("rightmost", 0, -1.0, width),
                ("topmost", 1, 1.0, height), ("bottommost", 1, -1.0, height))  # fmt: skip
        for word, axis, sign, side in ends:
            ranked = sorted(self.truth.objects, key=lambda o: sign * (o.x, o.y)[axis])
            first, second = ranked[0], ranked[1]
            gap = sign * ((second.x, second.y)[axis] - (first.x, first.y)[axis])
            if first.id != t.id and gap >= 0.12 * side:
                return f"the {word} object is a {first.color} {first.shape}"
        # Its nearest neighbour, where the next is a good deal farther (a person says
        # "the one beside it" loosely: the robot may find that it names no one object).
        others = sorted(
            (o for o in self.truth.objects if o.id != t.id),
            key=lambda o: np.hypot(o.x - t.x, o.y - t.y),
        )
        near, far = others[0], others[1]
        d_near = np.hypot(near.x - t.x, near.y - t.y)
        if np.hypot(far.x - t.x, far.y - t.y) >= 1.3 * d_near:
            dx, dy = near.x - t.x, near.y - t.y
            if abs(dx) >= 1.5 * abs(dy):
                where = "the one beside it"
            elif abs(dy) >= 1.5 * abs(dx):
                where = "the one above it" if dy < 0 else "the one below it"
            else:
                return None
            return f"{where} is a {near.color} {near.shape}"
        for row, col in ((0, 0), (0, 2), (2, 0), (2, 2)):
            x0, x1 = col * width / 3, (col + 1) * width / 3
            y0, y1 = row * height / 3, (row + 1) * height / 3
            mx, my = 0.15 * width, 0.15 * height  # well beyond the region margin
            inside = [
                o
                for o in self.truth.objects
                if x0 - mx <= o.x < x1 + mx and y0 - my <= o.y < y1 + my
            ]
            if len(inside) == 1 and inside[0].id != t.id:
                o = inside[0]
                return f"{ROWS[row]} {COLUMNS[col]} is a {o.color} {o.shape}"
        return None


@pytest.mark.parametrize(
    ("objects", "seed"), [(20, 3), (25, 4), (30, 5), (20, 9), (25, 13), (30, 11)]
)
def test_a_person_who_slips_and_repairs_teaches_every_label_right(objects: int, seed: int) -> None:
    truth = scene_for_seed(objects, seed=seed)
    perceived = perceive(render(truth))
    kb = KnowledgeBase.from_scene(perceived, knows="")
    engine = Engine(kb, "proposed", seed=seed, reading="human")
    conversation = Conversation(Robot(engine, load_parser()), [], Policy(point=True))
    to_truth = match_truth(perceived, truth)
    person = Slipper(truth, to_truth, np.random.default_rng(seed), kb)
    summary = conversation.run(person)
    assert set(person.done) == set(MOVES), person.done
    wrong = [
        (o.id, kb.label_of(o.id), f"{truth.object(to_truth[o.id]).color} "
         f"{truth.object(to_truth[o.id]).shape}")
        for o in perceived.objects
        if kb.label_of(o.id) != f"{truth.object(to_truth[o.id]).color} "
        f"{truth.object(to_truth[o.id]).shape}"
    ]  # fmt: skip
    assert not wrong, (wrong, person.said)
    assert summary.complete and summary.knowledge == 100.0
