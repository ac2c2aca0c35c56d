"""Repair in the conversation: answers with corrections, conflicts, new words, choices,
verification questions in core, and the learned and knowledge lines.

Each failure of the conversation that the repair work fixes is a test here,
run through the real conversation loop, engine and parser on the bundled scene12
(paper reading), which holds an orange trapezoid (bottom right), a red
parallelogram, a red octagon (center), a pink star, a green arrow, a blue
circle, a yellow hexagon, a grey square, a brown moon, a black triangle, a
green oval and a pink pentagon (center right).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from functools import cache
from pathlib import Path

import pytest

from curiobot.chat.conversation import Conversation, Policy, QuietObserver, Robot
from curiobot.chat.messages import QuestionRecord, Reply, RobotLine
from curiobot.chat.session import ChatOptions, knowledge_base, load_scene_for_chat
from curiobot.core.answer import Answer
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.measures import at_stake, gamma, verification_score
from curiobot.core.queries import templates
from curiobot.core.verification import verification
from curiobot.nlu import load_parser

CENTER = "What is the label of the object in the center of the scene?"
CENTER_RIGHT = "What is the label of the object at the center right of the scene?"


@cache
def _scene() -> object:
    return load_scene_for_chat(ChatOptions(scene="scene12", semantics="paper"))


@cache
def _parser() -> object:
    return load_parser()


def _kb(knows: str | None = None) -> KnowledgeBase:
    options = ChatOptions(scene="scene12", semantics="paper")
    if knows is not None:
        options = ChatOptions(scene="scene12", semantics="paper", knows=knows)
    return knowledge_base(_scene().perceived, options, None)  # type: ignore[attr-defined]


class _Records(QuietObserver):
    def __init__(self) -> None:
        self.records: list[QuestionRecord] = []

    def on_record(self, record: QuestionRecord) -> None:
        self.records.append(record)


class _Talk:
    """A conversation stepped by hand: say a reply, read the robot's lines."""

    def __init__(self, kb: KnowledgeBase, policy: Policy | None = None) -> None:
        self.kb = kb
        self.engine = Engine(kb, "proposed", seed=0, reading="paper")
        self.log = _Records()
        self.conversation = Conversation(
            Robot(self.engine, _parser()),  # type: ignore[arg-type]
            [self.log],
            policy or Policy(),
            clock=iter(range(10_000)).__next__,  # type: ignore[arg-type]
        )
        self.lines = _texts(self.conversation.start())

    def say(self, text: str) -> list[str]:
        self.lines = _texts(self.conversation.receive(Reply(text)))
        return self.lines

    @property
    def question(self) -> str:
        return self.lines[-1]


def _texts(lines: list[RobotLine]) -> list[str]:
    return [line.text for line in lines]


def _known(kb: KnowledgeBase) -> set[str]:
    return set(kb.known_labels())


# --------------------------------------------------------------------------- answer + correction


def test_an_answer_given_with_a_correction_is_taken_as_an_answer() -> None:
    talk = _Talk(_kb())
    talk.say("a red octagon")
    assert talk.question.startswith("What is the label of the object in the bottom right corner")
    lines = talk.say("oh, you mean the blue one: a blue trapezoid")
    assert lines[0] == "Learned: blue trapezoid."
    assert "blue trapezoid" in _known(talk.kb)
    assert talk.log.records[-1].outcome == "answered"
    assert talk.engine.outcomes.get("ambiguous", 0) == 0


# --------------------------------------------------------------------------- conflicts


def _pink_conflict() -> _Talk:
    """Up to the pink pentagon (pink known from the start), answered "red"."""
    talk = _Talk(_kb())
    for reply in ("a red octagon", "an orange trapezoid", "a grey square", "a brown moon"):
        talk.say(reply)
    talk.say("a yellow hexagon")
    assert talk.question == CENTER_RIGHT
    lines = talk.say("that's the red pentagon again")
    assert lines == ["Earlier I learned that this color is pink. Is it red?"]
    return talk


def test_a_conflicting_answer_asks_and_teaches_nothing_until_confirmed() -> None:
    talk = _pink_conflict()
    known = _known(talk.kb)
    assert "red pentagon" not in known and "pentagon" not in known and "pink pentagon" not in known
    pending = talk.conversation.pending
    assert pending is not None and pending.query.text == CENTER_RIGHT  # the question stands
    target = pending.query.target
    assert talk.kb.feature_label(target, "shape") is None  # not even the shape, yet
    assert talk.kb.feature_label(target, "color") == "pink"


def test_a_confirmed_conflict_relabels_the_instance() -> None:
    talk = _pink_conflict()
    lines = talk.say("yes")
    assert lines[0] == "Changed: this color is red now, not pink; that changes 2 objects."
    assert lines[1] == "Learned: red pentagon."
    # The instance is relabeled, so the pink star is a red star too: no blend.
    known = _known(talk.kb)
    assert "red star" in known and "pink star" not in known and "pink pentagon" not in known
    assert not any("kept" in line or "noted" in line for line in lines)


@pytest.mark.parametrize("reply", ["no", "no, it is pink, sorry"])
def test_a_denied_conflict_withdraws_the_whole_reply(reply: str) -> None:
    """ "That's the red pentagon" about a pink object, then "no": the reply was about
    another object, so nothing in it is learned, and the question is asked again."""
    talk = _pink_conflict()
    before = talk.engine.questions
    lines = talk.say(reply)
    assert lines == ["OK, I'll leave that answer out.", CENTER_RIGHT]
    known = _known(talk.kb)
    assert "pentagon" not in known and "pink pentagon" not in known and "red pentagon" not in known
    assert talk.conversation.pending is not None
    assert talk.conversation.pending.query.text == CENTER_RIGHT
    assert talk.engine.questions == before + 1  # asked again: a question posed
    outcomes = [r.outcome for r in talk.log.records[-2:]]
    assert outcomes == ["retracted", "denied"]  # the question's row, then its check's


def test_a_denial_that_answers_anew_is_taken_as_the_answer() -> None:
    talk = _pink_conflict()
    lines = talk.say("no, it's a pink pentagon")
    assert lines[0] == "Learned: pink pentagon."
    assert "pink pentagon" in _known(talk.kb) and "red pentagon" not in _known(talk.kb)


def test_no_blend_is_said_or_learned_on_a_conflict() -> None:
    """The old failure: "I noted your red but kept blue" and "blue triangle" learned."""
    talk = _pink_conflict()
    lines = talk.say("yes")
    assert not any(line.startswith("Hmm, I had") for line in lines)
    assert "pink pentagon" not in _known(talk.kb)


def test_an_unclear_reply_to_a_check_asks_again_then_keeps_the_old_label() -> None:
    talk = _pink_conflict()
    assert talk.say("hmm") == ["Please answer yes or no."]
    assert talk.say("the weather is nice") == ["Please answer yes or no."]
    lines = talk.say("what?")
    assert lines[0] == "OK, I'll leave that answer out."  # no clear yes: nothing learned
    assert "red pentagon" not in _known(talk.kb) and "pink pentagon" not in _known(talk.kb)


def test_confirmation_rows_in_the_event_log() -> None:
    talk = _pink_conflict()
    talk.say("yes")
    # In the order of the turns: the question and its reply, then the check and its.
    answered, confirm = talk.log.records[-2:]
    doc = confirm.to_json()
    assert doc["outcome"] == "confirmed" and doc["reply"] == "yes"
    assert doc["question"] == CENTER_RIGHT
    assert doc["check"] == {
        "kind": "conflict",
        "question": "Earlier I learned that this color is pink. Is it red?",
        "feature": "color",
        "known": "pink",
        "given": "red",
        "answer": "that's the red pentagon again",  # the reply the check was about
    }
    assert answered.outcome == "answered" and "check" not in answered.to_json()
    assert answered.reply == "that's the red pentagon again"
    json.dumps(doc)  # a JSONL row


def test_the_batch_policy_asks_no_confirmation() -> None:
    """Batch mode keeps the old update (a conflict is recorded, the known label kept)."""
    talk = _Talk(_kb(), Policy(confirm=False))
    for reply in ("a red octagon", "an orange trapezoid", "a grey square", "a brown moon"):
        talk.say(reply)
    talk.say("a yellow hexagon")
    lines = talk.say("that's the red pentagon again")
    assert lines[0] == "Learned: pink pentagon."
    assert len(talk.kb.conflicts) == 1


# --------------------------------------------------------------------------- new words, choices


def test_a_new_color_word_is_asked_once_and_learned_on_yes() -> None:
    talk = _Talk(_kb())
    assert talk.question == CENTER
    assert talk.say("it's a blorange octagon") == ["Is 'blorange' the name of this color?"]
    assert "blorange" not in _known(talk.kb) and "octagon" not in _known(talk.kb)
    lines = talk.say("yes")
    assert lines[0] == "Learned: blorange octagon. I also know the color of 1 other object now."
    assert talk.log.records[-1].to_json()["check"]["kind"] == "new_word"


def test_a_new_word_refused_is_not_learned() -> None:
    talk = _Talk(_kb())
    talk.say("it's a blorange octagon")
    lines = talk.say("no")
    assert lines[0] == "OK, I won't learn 'blorange'."
    assert lines[1] == "Learned: octagon."
    assert "blorange" not in _known(talk.kb)


def test_a_name_that_fits_two_shapes_asks_which() -> None:
    talk = _Talk(_kb())
    # The octagon looks more like a square than a slanted parallelogram: named first.
    assert talk.say("a red diamond") == ["Do you mean a square or a parallelogram?"]
    assert talk.say("hmm") == ["Please tell me which one: square or parallelogram."]
    lines = talk.say("the parallelogram")
    assert lines[0].startswith("Learned: red parallelogram.")  # the person decides
    assert talk.log.records[-1].to_json()["check"]["choices"] == ["square", "parallelogram"]


def test_a_word_near_a_shape_asks_before_it_is_learned() -> None:
    talk = _Talk(_kb())
    assert talk.say("a red X") == ["Do you mean a cross?"]
    assert "x" not in _known(talk.kb)
    assert talk.say("yes")[0].startswith("Learned: red cross.")


def test_a_real_color_name_is_learned_without_asking() -> None:
    talk = _Talk(_kb())
    lines = talk.say("a chartreuse octagon")
    assert lines[0].startswith("Learned: chartreuse octagon.")


# --------------------------------------------------------------------------- learned line


def test_the_learned_line_says_which_feature_spread() -> None:
    talk = _Talk(_kb())
    lines = talk.say("a red octagon")
    assert lines[0] == "Learned: red octagon. I also know the color of 1 other object now."
    assert not any("That also labels" in line for line in lines)


def test_the_knowledge_line_counts_objects_labeled() -> None:
    from curiobot.chat.ui import text as ui_text

    line = ui_text.line("knowledge", percent="42%", labeled=3, objects=12)
    assert line == "Knowledge: 42% of labels, 3 of 12 objects"


# --------------------------------------------------------------------------- verification in core


def _held(kb: KnowledgeBase) -> tuple[int, int]:
    """The instance of the red octagon's color, once the answer taught it."""
    kb.apply(kb.ids[_center(kb)], Answer.of(color="red", shape="octagon"))
    j = _center(kb)
    return 0, int(kb.instances[0, j])


def _center(kb: KnowledgeBase) -> int:
    regions = list(kb.regions)
    return regions.index(4)


def test_core_phrases_a_yes_no_question_about_a_held_label() -> None:
    kb = _kb()
    inst = _held(kb)
    found = verification(kb, inst)
    assert found is not None
    q = found.query
    assert q.is_verification and q.matches == 1
    assert q.text.startswith("Is the ") and q.text.endswith("?")
    assert q.text.startswith(f"Is the {templates().type_word(q.type)} of the ")
    said = dict(q.asserted)
    assert said["color"] == "red"
    # The open question of the same context, and never the label in doubt in it.
    assert found.open_text.startswith("What is the ")
    assert "red" not in found.open_text
    assert q.text.endswith(" red?") or q.text.endswith(" a red octagon?")
    assert (0, inst[1]) in found.instances


def test_no_verification_for_an_unlabeled_instance() -> None:
    kb = _kb()
    j = _center(kb)
    assert verification(kb, (0, int(kb.instances[0, j]))) is None


def test_the_verification_measure_counts_the_labels_at_stake() -> None:
    kb = _kb()
    i, k = _held(kb)
    members = int((kb.instances[i] == k).sum())
    labeled = int(((kb.instances[i] == k) & kb.ls_mask()).sum())
    assert at_stake(kb, i, k) == members + labeled == 3  # two red objects, the octagon in LS
    assert verification_score(kb, i, k, 1) == pytest.approx(3 * 0.5)
    assert verification_score(kb, i, k, 3) == pytest.approx(3 * float(gamma(3)))


def test_the_verify_template_lives_in_the_data_file() -> None:
    raw = (Path(__file__).resolve().parents[2] / "core" / "data" / "templates.toml").read_text()
    assert "[verify]" in raw and "Is the {type} of the {subject} {label}?" in raw


def _verifying(noise: float = 0.0) -> Iterator[tuple[str, str]]:
    """(question, reply) pairs of a batch run with the noise policy on scene12."""
    from curiobot.chat.batch.config import BatchConfig, SceneTask
    from curiobot.chat.batch.runner import play, prepare

    config = BatchConfig(strategies=("proposed",), noise=noise, verify=True)
    task = SceneTask(scene="scene12", objects=12, seed=0)
    played = play(prepare(task), "proposed", config, parser=_parser())
    for record in played.records:
        yield record.selection.query.text, record.reply or ""


def test_the_noise_policy_asks_core_verification_questions() -> None:
    pairs = list(_verifying(noise=0.2))
    checks = [(q, r) for q, r in pairs if q.startswith("Is the ")]
    assert checks, "the noise policy asked no verification question"
    assert all(r == "Yes." or r.startswith("No, ") for _, r in checks)
    assert any(r.startswith("No, ") for _, r in checks)  # noise 0.2 says some wrong labels


# --------------------------------------------------------------------------- chat --verify


def test_chat_verify_asks_a_yes_no_question_after_an_answer(tmp_path: Path) -> None:
    import subprocess

    from chat_driver import chat_env, curiobot

    log = tmp_path / "log.jsonl"
    run = subprocess.run(
        [*curiobot(), "chat", "--semantics", "paper", "--verify", "--log", str(log)],
        input="a red octagon\nyes\n/quit\n",
        capture_output=True,
        text=True,
        timeout=120,
        env=chat_env(tmp_path / "state"),
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    verify = "Is the label of the object in the center of the scene a red octagon?"
    assert verify in lines
    assert lines[lines.index(verify) + 1] == "Thanks, that confirms it."
    rows = [json.loads(row) for row in log.read_text().splitlines()]
    asked = next(r for r in rows if r["question"] == verify)
    assert asked["asserted"] == [["color", "red"], ["shape", "octagon"]]
    assert asked["outcome"] == "answered" and asked["reply"] == "yes"


def test_chat_help_lists_verify() -> None:
    import subprocess

    from chat_driver import curiobot

    run = subprocess.run([*curiobot(), "chat", "--help"], capture_output=True, text=True)
    assert "--verify" in run.stdout and "yes/no" in run.stdout
