"""The chat in a real terminal multiplexer: what a person at a keyboard sees.

tmux runs `curiobot chat` in a 120 x 40 pane (and at 140 x 50 and 80 x 24 for the
screen tests: the question on screen, the pointing marker, the text listing
without color); the test types replies with
send-keys, completes one label with Tab, asks /why, takes an answer back with
/undo and quits, reading the pane with capture-pane after each step. Every
wait polls the pane until what it expects shows (or a timeout), never a blind
sleep. A Tab is sent only once the text before it shows: prompt_toolkit drops
a Tab that arrives in the same burst as that text.

Skips, visibly, where tmux is missing (.ci/run installs it with apt-get).
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
from chat_driver import curiobot

from curiobot.chat.sim.oracle import Oracle
from curiobot.scenes.bundled import load_bundled
from curiobot.scenes.palette import DEFAULT_COLORS
from curiobot.scenes.shapes import SHAPES

pytestmark = pytest.mark.tmux

TIMEOUT = 60.0
# The robot's questions, not the ones quoted in the /why table.
_QUESTION = re.compile(r"robot › (What is the [^?\n]*\?)")


class Pane:
    """One tmux server (its own socket, so the user's tmux is never touched) and its pane."""

    def __init__(self, tmux: str) -> None:
        self.tmux = tmux
        self.socket = f"curiobot-test-{os.getpid()}-{uuid.uuid4().hex[:8]}"

    def _run(self, *args: str) -> str:
        out = subprocess.run(
            [self.tmux, "-L", self.socket, *args], capture_output=True, text=True, timeout=30
        )
        return out.stdout

    def start(self, command: str, size: tuple[int, int] = (120, 40)) -> None:
        cols, rows = size
        self._run("new-session", "-d", "-s", "chat", "-x", str(cols), "-y", str(rows), command)

    def text(self) -> str:
        """The whole pane, history included, wrapped lines joined (-J)."""
        return self._run("capture-pane", "-p", "-J", "-S", "-", "-t", "chat")

    def visible(self, *, colors: bool = False) -> str:
        """What is on screen now (no history); with `colors`, the escape codes too (-e)."""
        return self._run("capture-pane", "-p", *(["-e"] if colors else ["-J"]), "-t", "chat")

    def type(self, text: str) -> None:
        self._run("send-keys", "-t", "chat", "-l", text)

    def key(self, name: str) -> None:
        self._run("send-keys", "-t", "chat", name)

    def wait(self, ok: Callable[[str], bool], what: str, timeout: float = TIMEOUT) -> str:
        deadline = time.monotonic() + timeout
        while True:
            text = self.text()
            if ok(text):
                return text
            if time.monotonic() > deadline:
                raise AssertionError(f"pane never showed {what}; it shows:\n{text[-3000:]}")
            time.sleep(0.1)

    def kill(self) -> None:
        self._run("kill-server")


@pytest.fixture
def pane() -> Iterator[Pane]:
    tmux = shutil.which("tmux")
    if tmux is None:
        pytest.skip("tmux is not installed here (.ci/run installs it with apt-get)")
    p = Pane(tmux)
    yield p
    p.kill()


def _last_line(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def _at_prompt(text: str) -> bool:
    return _last_line(text).startswith("you ›")


def _questions(text: str) -> list[str]:
    return _QUESTION.findall(text)


def _unique_prefix(word: str, words: set[str]) -> str | None:
    """The shortest proper prefix of `word` that no other word starts with."""
    for n in range(1, len(word)):
        prefix = word[:n]
        if not any(w != word and w.startswith(prefix) for w in words):
            return prefix
    return None


def _sure(oracle: Oracle, question: str) -> str:
    """The oracle's answer in words, said without a hedge: a hedged one ("I think it's
    ...") is confirmed first, which the tests of the terminal leave to others."""
    for _ in range(50):
        reply = oracle.answer(question)
        if not reply.hedged:
            return reply.text
    raise AssertionError(f"the oracle hedges every answer to {question!r}")


def test_tmux_session_with_tab_why_undo(pane: Pane, tmp_path: Path) -> None:
    kb, log = tmp_path / "kb.json", tmp_path / "log.jsonl"
    truth = load_bundled("scene12")
    natural = Oracle(truth, np.random.default_rng(5))
    plain = Oracle(truth, np.random.default_rng(5), natural=False)
    chat = " ".join(
        shlex.quote(p) for p in [*curiobot(), "chat", "--kb", str(kb), "--log", str(log)]
    )
    env = (
        f"CURIOBOT_STATE_DIR={shlex.quote(str(tmp_path / 'state'))} "
        f"TMPDIR={shlex.quote(str(tmp_path))}"
    )
    pane.start(f"cd {shlex.quote(str(tmp_path))} && env {env} {chat}; echo CHAT-EXIT=$?; sleep 120")

    # The start: the scene drawn, its PNG path, what the robot knows, the first question.
    screen = pane.wait(lambda t: _at_prompt(t) and bool(_questions(t)), "the first question")
    assert "▀" in screen and "Scene image: " in screen
    assert "In this scene I already know pink star and green arrow" in screen

    # 1. Type a reply in the simulated human's words.
    question = _questions(screen)[-1]
    reply = _sure(natural, question)
    pane.type(reply)
    pane.wait(lambda t: _last_line(t).endswith(reply), "the typed reply")
    pane.key("Enter")
    screen = pane.wait(lambda t: t.count("Learned: ") == 1 and _at_prompt(t), "Learned")
    assert "Knowledge ━" in screen  # the progress bar
    labels_before = {m["label"] for m in json.loads(kb.read_text())["models"]}

    # 2. /why: the top candidates with their scores.
    pane.type("/why")
    pane.wait(lambda t: _last_line(t).endswith("/why"), "/why typed")
    pane.key("Enter")
    screen = pane.wait(lambda t: "My top" in t and _at_prompt(t), "the /why table")
    header = next(line for line in screen.splitlines() if "┃" in line and "beta" in line)
    for column in ("question", "beta", "gamma", "alpha", "delta", "x"):
        assert column in header

    # 3. Answer the next question with Tab completing its last label.
    question = _questions(screen)[-1]
    answer = plain.answer(question).text
    words = set(DEFAULT_COLORS) | set(SHAPES)
    *head, last = answer.split()
    prefix = _unique_prefix(last, words)
    assert prefix is not None, f"no label to complete in {answer!r}"
    typed = " ".join([*head, prefix])
    pane.type(typed)
    pane.wait(lambda t: _last_line(t).endswith(typed), "the text before Tab")
    pane.key("Tab")
    pane.wait(lambda t: _last_line(t).endswith(answer), f"Tab completing {prefix!r} to {last!r}")
    pane.key("Enter")
    screen = pane.wait(lambda t: t.count("Learned: ") == 2 and _at_prompt(t), "the second Learned")
    assert f"you › {answer}" in screen
    labels_after = {m["label"] for m in json.loads(kb.read_text())["models"]}
    assert labels_after > labels_before  # saved after the update

    # 4. /undo takes that answer back, in the display and in the saved file.
    pane.type("/undo")
    pane.wait(lambda t: _last_line(t).endswith("/undo"), "/undo typed")
    pane.key("Enter")
    screen = pane.wait(lambda t: "Undone. Knowledge is now" in t and _at_prompt(t), "Undone")
    assert {m["label"] for m in json.loads(kb.read_text())["models"]} == labels_before

    # 5. /quit ends the session cleanly.
    pane.type("/quit")
    pane.wait(lambda t: _last_line(t).endswith("/quit"), "/quit typed")
    pane.key("Enter")
    screen = pane.wait(lambda t: "CHAT-EXIT=" in t, "the chat's exit")
    assert "CHAT-EXIT=0" in screen
    assert "Done: " in screen and "Traceback" not in screen
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["outcome"] for r in rows] == ["answered", "answered", "withdrawn", "quit"]
    assert rows[1]["reply"] == answer


# --------------------------------------------------------------------------- the screen


#: A cell painted in the pointing marker's magenta (no palette color comes close).
_MAGENTA = re.compile(r"\x1b\[[0-9;]*[34]8;2;(\d+);(\d+);(\d+)")


def _flat(text: str) -> str:
    """The pane's words with every line break gone: rich wraps long lines at the width."""
    return " ".join(text.split())


def _asked(text: str) -> list[str]:
    return re.findall(r"robot › (What is the [^?]*\?)", _flat(text))


def _magenta_cells(colored: str) -> int:
    return sum(
        1
        for m in _MAGENTA.finditer(colored)
        if int(m[1]) > 200 and int(m[2]) < 80 and int(m[3]) > 200
    )


def _chat_command(tmp_path: Path, *args: str, env: str = "") -> str:
    chat = " ".join(shlex.quote(p) for p in [*curiobot(), "chat", *args])
    env = (
        f"CURIOBOT_STATE_DIR={shlex.quote(str(tmp_path / 'state'))} "
        f"TMPDIR={shlex.quote(str(tmp_path))} {env}"
    )
    return f"cd {shlex.quote(str(tmp_path))} && env {env} {chat}; echo CHAT-EXIT=$?; sleep 120"


def _send(pane: Pane, text: str) -> None:
    pane.type(text)
    pane.wait(lambda t: _input(t).endswith(text), f"{text!r} typed")
    pane.key("Enter")


def _input(text: str) -> str:
    """The prompt line: what the person is typing."""
    lines = [line for line in text.splitlines() if line.startswith("you ›")]
    return lines[-1].rstrip() if lines else ""


@pytest.mark.parametrize("size", [(140, 50), (80, 24)], ids=["140x50", "80x24"])
def test_the_question_stays_on_screen_and_point_marks_its_object(
    pane: Pane, tmp_path: Path, size: tuple[int, int]
) -> None:
    cols, rows = size
    truth = load_bundled("scene12")
    natural = Oracle(truth, np.random.default_rng(5))
    pane.start(_chat_command(tmp_path, env="CURIOBOT_GRAPHICS=off"), size)
    screen = pane.wait(lambda t: _at_prompt(t) and bool(_questions(t)), "the first question")
    # The drawing: at most half of the pane's rows, centered in its width.
    drawn = [line for line in screen.splitlines() if "▀" in line]
    assert 0 < len(drawn) <= rows // 2
    assert all(len(line.rstrip()) <= cols for line in drawn)
    assert screen.count("/scene shows the picture again.") == 1
    assert "Scene image: " in screen
    assert _magenta_cells(pane.visible(colors=True)) == 0

    # Three answers; after each, the question now asked is on screen, above the prompt.
    for n in range(1, 4):
        question = _asked(pane.text())[-1]
        _send(pane, _sure(natural, question))
        pane.wait(lambda t, n=n: t.count("Learned: ") == n and _at_prompt(t), f"answer {n}")
        visible = pane.visible()
        current = _asked(pane.text())[-1]
        assert current in _flat(visible), f"the question {current!r} is off screen:\n{visible}"
        assert _at_prompt(visible)

    # /point: the marker is drawn in the pane, the marked picture's path is printed,
    # and the question is asked again below the picture.
    current = _asked(pane.text())[-1]
    _send(pane, "/point")
    screen = pane.wait(lambda t: "The marked picture: " in t and _at_prompt(t), "the marker")
    colored = pane.visible(colors=True)
    assert _magenta_cells(colored) >= 8, colored[-2000:]
    assert current in _flat(pane.visible())
    marked = Path(screen.split("The marked picture: ")[1].split()[0])
    assert marked.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    _send(pane, "/quit")
    screen = pane.wait(lambda t: "CHAT-EXIT=" in t, "the chat's exit")
    assert "CHAT-EXIT=0" in screen and "Traceback" not in screen
    assert "1 question needed pointing." in screen
    assert not marked.exists()  # the session's temporary folder went with it


@pytest.mark.parametrize("how", ["NO_COLOR=1", "--no-color"])
def test_without_color_the_scene_is_a_text_listing(pane: Pane, tmp_path: Path, how: str) -> None:
    args, env = (("--no-color",), "") if how == "--no-color" else ((), how)
    pane.start(_chat_command(tmp_path, *args, env=env), (80, 24))
    screen = pane.wait(lambda t: _at_prompt(t) and bool(_questions(t)), "the first question")
    assert "▀" not in screen
    assert "The scene, 12 objects" in screen
    rows = re.findall(r"^ +\d+\. (\w[\w ]*?) +color (\S+) +shape (\S+)", screen, re.M)
    assert len(rows) == 12
    regions = {r[0] for r in rows}
    assert regions <= {
        "top left", "top center", "top right", "center left", "center", "center right",
        "bottom left", "bottom center", "bottom right",
    }  # fmt: skip
    # What the robot knows is listed (the paper's pink star and green arrow), the rest is "?".
    assert ("pink", "star") in {(r[1], r[2]) for r in rows}
    assert any(r[1] == "?" for r in rows)
    _send(pane, "/point")
    screen = pane.wait(lambda t: "The marked picture: " in t and _at_prompt(t), "the marker")
    assert re.search(r"^=> +\d+\. ", screen, re.M)  # the marked object's row
    _send(pane, "/quit")
    pane.wait(lambda t: "CHAT-EXIT=0" in t, "the chat's exit")
