"""The chat through pipes, as a script or another program talks to it.

The main test is a whole conversation on a bundled scene with the installed
`curiobot` as a subprocess: a small driver reads each question line and
writes the simulated human's reply. The simulated human (chat.sim.oracle) works
out which object the question means from the question's text and the ground
truth only, never from the log's `target`, and phrases its answers in varied
ways, so the robot's NLU is in the loop. Afterwards every label the robot
learned is checked against the ground truth, object by object.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from chat_driver import QUESTION, PipedChat, chat_env, is_check, run_curiobot

from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import DEFAULT_PANEL
from curiobot.core.bound import lower_bound
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.memory import Memory
from curiobot.scenes.bundled import PAPER_KNOWS as DEFAULT_KNOWS
from curiobot.scenes.bundled import load_bundled
from curiobot.scenes.model import Scene, load_scene
from curiobot.scenes.perception import match_truth, perceive
from curiobot.scenes.render import render

_ESCAPE = re.compile(r"\x1b|\x9b")


def _converse(chat: PipedChat, oracle: Oracle, limit: int) -> tuple[list[str], list[str]]:
    """Answer every question with the oracle's words until the chat ends."""
    questions, replies = [], []
    while (line := chat.next_line()) is not None:
        if line.startswith(QUESTION):
            assert len(questions) < limit, "the chat asks more questions than it may"
            reply = oracle.answer(line).text
            questions.append(line)
            replies.append(reply)
            chat.send(reply)
        elif is_check(line):
            # "You don't sound sure: is it ...?" after a hedged answer: the same answer again
            chat.send(oracle.answer(questions[-1]).text)
    return questions, replies


@pytest.mark.parametrize(("scene", "semantics"), [("scene12", "human"), ("scene20", "paper")])
def test_piped_conversation_learns_every_label_correctly(
    tmp_path: Path, scene: str, semantics: str
) -> None:
    truth = load_bundled(scene)
    # Under the human reading the simulated human reads as a panel of people would.
    panel = DEFAULT_PANEL if semantics == "human" else None
    oracle = Oracle(truth, np.random.default_rng(11), panel=panel)
    kb_path, log_path = tmp_path / "kb.json", tmp_path / "log.jsonl"
    args = ["chat", "--scene", scene, "--kb", str(kb_path), "--log", str(log_path)]
    args += ["--semantics", semantics]
    chat = PipedChat(args, tmp_path, chat_env(tmp_path / "state"))
    questions, replies = _converse(chat, oracle, limit=10 * len(truth.objects))
    code, err = chat.finish()
    out = chat.lines

    assert code == 0, err
    assert err == ""
    # Piped output: plain lines, no escape codes, no drawing, one line per utterance.
    assert not any(_ESCAPE.search(line) for line in out)
    assert not any("▀" in line for line in out)
    assert any(line.startswith("I know every label in this scene now.") for line in out)
    assert out[-1] == f"What I know is saved in {kb_path}."
    m = len(truth.objects)
    assert f"Knowledge: 100% of labels, {m} of {m} objects" in out
    # The questions: all in the grammar, none ambiguous to the human, and varied replies.
    readings = [oracle.read(q) for q in questions]
    assert all(r.x == 1 for r in readings), [
        q for q, r in zip(questions, readings, strict=True) if r.x != 1
    ]
    assert len(set(replies)) > len(replies) // 2
    assert len({r.split()[0].lower() for r in replies}) >= 3  # not one template
    # The log has one row per question, in order, all answered; a hedged answer's
    # confirmation follows its question's row.
    every = [json.loads(line) for line in log_path.read_text().splitlines()]
    rows = [r for r in every if "check" not in r]
    assert [r["question"] for r in rows] == questions
    assert {r["outcome"] for r in rows} == {"answered"}
    checks = [r for r in every if "check" in r]
    assert {r["check"]["kind"] for r in checks} <= {"hedge"}
    assert {r["outcome"] for r in checks} <= {"confirmed"}
    for k, r in enumerate(every):
        if "check" in r:
            assert every[k - 1]["question"] == r["question"]  # right after what it checks
    assert rows[-1]["knowledge"] == 100.0
    assert all(r["latency"] is not None and r["latency"] >= 0 for r in rows)

    # Every label the robot now holds equals the ground truth, object by object:
    # rebuild its knowledge of the scene from the saved file alone.
    perceived = perceive(render(truth))
    kb = KnowledgeBase.from_scene(
        perceived, knows="", memory=Memory.from_json(json.loads(kb_path.read_text()))
    )
    to_truth = match_truth(perceived, truth)
    assert kb.complete
    # No run can beat SPEC's lower bound, and the chat's questions are near it.
    start = KnowledgeBase.from_scene(perceived, knows=DEFAULT_KNOWS)
    assert lower_bound(start) <= len(questions) <= 2 * lower_bound(start)
    for o in perceived.objects:
        t = truth.object(to_truth[o.id])
        assert kb.feature_label(o.id, "color") == t.color
        assert kb.feature_label(o.id, "shape") == t.shape
        assert kb.label_of(o.id) == f"{t.color} {t.shape}"


def test_the_human_reading_stops_and_says_so_when_no_clear_question_is_left(
    tmp_path: Path,
) -> None:
    # dense20 (`scene new --objects 20 --seed 22`) has a tight cluster of one-of-a-kind
    # objects: once the robot has learned what it can ask clearly, it names how many
    # objects it cannot describe and stops.
    scene_path = Path(__file__).parent / "data" / "dense20.json"
    truth = load_scene(scene_path)
    assert isinstance(truth, Scene)
    oracle = Oracle(truth, np.random.default_rng(11), panel=DEFAULT_PANEL)
    log_path = tmp_path / "log.jsonl"
    chat = PipedChat(
        ["chat", "--scene", str(scene_path), "--log", str(log_path), "--no-point"],
        tmp_path,
        chat_env(tmp_path / "state"),
    )
    questions, _ = _converse(chat, oracle, limit=200)
    code, err = chat.finish()
    assert code == 0, err
    stop = [line for line in chat.lines if line.startswith("I can't find words for ")]
    assert len(stop) == 1 and "objects" in stop[0]
    assert all(oracle.read(q).agreed is not None for q in questions)
    rows = [json.loads(line) for line in log_path.read_text().splitlines()]
    assert {r["outcome"] for r in rows if "check" not in r} == {"answered"}
    assert {r["semantics"] for r in rows} == {"human"} and {r["matches"] for r in rows} == {1}


def test_piped_replies_the_robot_cannot_use_get_help_and_the_question_stands(
    tmp_path: Path,
) -> None:
    truth = load_bundled("scene12")
    oracle = Oracle(truth, np.random.default_rng(3))
    chat = PipedChat(["chat"], tmp_path, chat_env(tmp_path / "state"))
    first = chat.question()
    chat.send("")
    assert chat.next_line() == "Please type an answer, or /help."
    chat.send(b"\xff\xfe\xfa")  # invalid UTF-8: read as replacement characters
    hint = chat.next_line()
    assert hint is not None and hint.startswith("Sorry, I didn't catch")
    chat.send("x" * (1 << 20))  # a 1 MB line is refused before it reaches the parser
    notice = chat.next_line()
    assert notice is not None and "too long" in notice
    # The question still stands: a real answer is taken.
    chat.teach(lambda: oracle.answer(first).text)

    second = chat.question()
    chat.send("hello there")  # small talk gets a word back, and the question again
    assert chat.next_line() == "Back to the scene:"
    assert chat.next_line() == second
    chat.send("\x1b[31m\x07\x01")
    hint = chat.next_line()
    assert hint is not None and hint.startswith(("Sorry", "Please")), hint
    # The third reply it cannot use makes it move on to another question.
    chat.send("asdfgh jkl")
    chat.until(lambda s: s == "Let's try another question.")
    assert chat.question() != second
    chat.close_input()
    code, err = chat.finish()
    assert code == 0 and err == ""


def test_dont_know_and_which_one_are_failed_questions(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    args = ["chat", "--log", str(log), "--semantics", "paper"]
    chat = PipedChat(args, tmp_path, chat_env(tmp_path / "state"))
    first = chat.question()
    chat.send("no idea")
    second = chat.question()
    assert second != first  # not asked again until the knowledge changes
    chat.send("which one?")
    chat.until(lambda s: s == "Let me put that another way.")
    third = chat.question()
    chat.close_input()
    code, _ = chat.finish()
    assert code == 0
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["outcome"] for r in rows] == ["dont_know", "ambiguous", "quit"]
    assert rows[2]["reask"] is True and rows[2]["target"] == rows[1]["target"]
    assert rows[2]["question"] == third and rows[2]["matches"] <= rows[1]["matches"]


def test_under_the_human_reading_which_one_bars_every_question_about_that_object(
    tmp_path: Path,
) -> None:
    log = tmp_path / "log.jsonl"
    chat = PipedChat(["chat", "--log", str(log)], tmp_path, chat_env(tmp_path / "state"))
    chat.question()
    chat.send("which one?")
    chat.until(lambda s: s == "OK, that question was not clear enough.")
    chat.question()
    chat.send("no idea")
    chat.question()
    chat.close_input()
    code, _ = chat.finish()
    assert code == 0
    assert "Let me put that another way." not in chat.lines
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["outcome"] for r in rows] == ["ambiguous", "dont_know", "quit"]
    # A failed question bars its object, whatever the wording, until something is
    # learned: with no other words for it, the robot marks it in the picture instead.
    assert rows[1]["target"] == rows[0]["target"] and rows[1]["pointed"] == "which_one"
    assert rows[2]["target"] not in (rows[0]["target"], rows[1]["target"])
    assert not any(r["reask"] for r in (rows[0], rows[2]))


def test_commands_in_piped_mode(tmp_path: Path) -> None:
    kb = tmp_path / "saved.json"
    stdin = "\n".join(["/help", "/why", "/known", "/scene", "/save " + str(kb), "/bogus", "/quit"])
    # Pictures in the session's temp folder go with it at exit; --png keeps them.
    png = tmp_path / "pictures" / "scene.png"
    args = ["chat", "--png", str(png)]
    result = run_curiobot(args, tmp_path, chat_env(tmp_path / "state"), stdin.encode())
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "/forget LABEL" in out and "/why" in out  # help lists the commands
    assert "beta=" in out and "delta=" in out  # /why
    assert "pink (color)" in out  # /known
    assert f"Saved what I know to {kb}." in out and kb.exists()
    assert "Unknown command /bogus" in out
    assert "Labeled picture: " in out
    picture = Path(out.split("Labeled picture: ")[1].splitlines()[0])
    assert picture == png.with_name("scene-known.png")
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("curiobot-*"))  # the temp folder is gone


def test_study_mode_hides_scores(tmp_path: Path) -> None:
    log = tmp_path / "study.jsonl"
    stdin = b"/help\n/why\nno idea\n"
    args = ["chat", "--study", "--log", str(log)]
    result = run_curiobot(args, tmp_path, chat_env(tmp_path / "state"), stdin)
    assert result.returncode == 0, result.stderr
    assert "/why" not in result.stdout.split("Commands:")[1].split("Answer a question")[0]
    assert "beta" not in result.stdout
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert len({r["session"] for r in rows}) == 1
    assert all(not {"beta", "gamma", "alpha", "delta"} & r.keys() for r in rows)


def test_oracle_demo_answers_visibly(tmp_path: Path) -> None:
    result = run_curiobot(
        ["chat", "--oracle", "--scene", "scene12"], tmp_path, chat_env(tmp_path / "state")
    )
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    asked = [i for i, line in enumerate(lines) if line.startswith(QUESTION)]
    assert asked and all(lines[i + 1].startswith("> ") for i in asked)
    assert lines[-1].startswith("I know every label in this scene now.")
    assert len(asked) >= 5
