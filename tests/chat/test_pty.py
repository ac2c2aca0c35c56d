"""The chat in a real pseudo-terminal (pexpect): the keyboard front end.

This is what a person at a terminal gets: prompt_toolkit reading the keys,
rich drawing the scene and the progress bar. The tests answer with the
simulated human's words (worked out from the question text and the ground
truth), leave with Ctrl-C or Ctrl-D, and check the exit, the saved knowledge
and that no traceback ever shows. The resume test restarts with the same --kb
and checks that nothing learned before the Ctrl-C was lost.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pexpect
import pytest
from chat_driver import PipedChat, chat_env, curiobot

from curiobot.chat.sim.oracle import Oracle
from curiobot.scenes.bundled import load_bundled

# Escape sequences rich and prompt_toolkit write; stripped before matching.
_ANSI = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]|\x1b\][^\x07]*\x07|\x1b[()][A-Z0-9]|\x1b[=>]")
_QUESTION = re.compile(r"What is the [^?\r\n]*\?")
TIMEOUT = 60


def _spawn(args: list[str], cwd: Path, state: Path) -> pexpect.spawn:
    # No CPR: pexpect never answers prompt_toolkit's cursor-position request.
    env = chat_env(state, PROMPT_TOOLKIT_NO_CPR="1", TERM="xterm-256color")
    exe, *rest = curiobot()
    child = pexpect.spawn(
        exe,
        [*rest, *args],
        cwd=str(cwd),
        env=env,
        dimensions=(50, 160),
        timeout=TIMEOUT,
        encoding="utf-8",
        codec_errors="replace",
    )
    child.delaybeforesend = 0.05
    child.logfile_read = io.StringIO()  # everything the terminal showed
    return child


def _screen(child: pexpect.spawn) -> str:
    return _plain(child.logfile_read.getvalue())


def _plain(text: str) -> str:
    return _ANSI.sub("", text)


def _next_question(child: pexpect.spawn) -> str:
    """Wait for the robot's next question and the prompt after it; the question text."""
    child.expect(r"What is the [^?\r\n]*\?")
    question = _plain(child.after)
    child.expect("you ›")
    match = _QUESTION.search(question)
    assert match is not None
    return match.group(0)


def _teach(child: pexpect.spawn, oracle: Oracle, question: str) -> None:
    """Answer a question until the robot says what it learned; a hedged answer's
    confirmation ("You don't sound sure: is it ...?") gets the answer again."""
    child.sendline(oracle.answer(question).text)
    while child.expect(["Learned: ", "You don't sound sure"]) == 1:
        child.expect("you ›")
        child.sendline(oracle.answer(question).text)


@pytest.fixture
def oracle() -> Oracle:
    return Oracle(load_bundled("scene12"), np.random.default_rng(7))


def test_keyboard_chat_answers_then_ctrl_c_saves_and_exits_0(
    tmp_path: Path, oracle: Oracle
) -> None:
    kb, log = tmp_path / "kb.json", tmp_path / "log.jsonl"
    child = _spawn(["chat", "--kb", str(kb), "--log", str(log)], tmp_path, tmp_path / "state")
    for _ in range(2):
        _teach(child, oracle, _next_question(child))
    child.expect("you ›")
    child.sendcontrol("c")
    child.expect(pexpect.EOF)
    child.close()
    screen = _screen(child)
    assert child.exitstatus == 0, screen
    assert "Traceback" not in screen
    assert "▀" in screen  # the scene was drawn in half blocks
    assert "Knowledge" in screen and "%" in screen  # the progress bar
    assert "Done: 3 questions asked" in screen  # the two answered and the one left
    # Saved after every update: the file holds the two answers' labels.
    memory = json.loads(kb.read_text())
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    answered = [r for r in rows if r["outcome"] == "answered"]
    assert len(answered) == 2 and rows[-1]["outcome"] == "quit"
    learned = {m["label"] for m in memory["models"]}
    for row in answered:
        parse = row["parse"]
        assert {parse["color"], parse["shape"]} - {None} <= learned
    # Input history is kept in the state directory (tests point it at a temp dir).
    history = (tmp_path / "state" / "history").read_text()
    assert all(row["reply"] in history for row in answered)


def test_ctrl_d_ends_cleanly(tmp_path: Path) -> None:
    child = _spawn(["chat"], tmp_path, tmp_path / "state")
    _next_question(child)
    child.sendcontrol("d")
    child.expect(pexpect.EOF)
    child.close()
    out = _screen(child)
    assert child.exitstatus == 0
    assert "Traceback" not in out and "Done: 1 question asked" in out


def test_resume_after_ctrl_c_loses_nothing(tmp_path: Path, oracle: Oracle) -> None:
    kb, log = tmp_path / "kb.json", tmp_path / "log.jsonl"
    child = _spawn(["chat", "--kb", str(kb), "--log", str(log)], tmp_path, tmp_path / "state")
    for _ in range(3):
        _teach(child, oracle, _next_question(child))
    _next_question(child)
    child.sendcontrol("c")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    before = [r["knowledge"] for r in rows if r["outcome"] == "answered"][-1]
    saved = kb.read_bytes()

    # Restart on the same scene with the same file: it picks up where it stopped.
    chat = PipedChat(["chat", "--kb", str(kb)], tmp_path, chat_env(tmp_path / "state"))
    known = chat.until(lambda s: s.startswith("In this scene I already know"))
    first = chat.question()
    chat.close_input()
    code, err = chat.finish()
    assert code == 0, err
    percent = re.search(r"knowledge (\d+)%", known)
    assert percent is not None and int(percent.group(1)) == round(before)
    # The questions already answered are not asked again.
    assert first not in {r["question"] for r in rows if r["outcome"] == "answered"}
    # Nothing new was learned in the second session, so the file is as it was.
    assert json.loads(kb.read_bytes()) == json.loads(saved)
