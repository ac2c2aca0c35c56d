"""Unit tests of the chat's parts that need no engine: input cleaning, the
piped human, Tab completion, the simulated human's speaker, the half-block
drawing, atomic saves, the log, the command registry."""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from curiobot.chat.commands import Command, Commands, wordings
from curiobot.chat.errors import UsageError
from curiobot.chat.messages import QuestionRecord, RobotLine
from curiobot.chat.persistence import (
    EventLog,
    atomic_write_text,
    check_writable_target,
    state_dir,
)
from curiobot.chat.sim.human import SimulatedHuman
from curiobot.chat.ui import text as ui_text
from curiobot.chat.ui.drawing import HALF_BLOCK, SceneDrawing, fit_cells, half_block_rows
from curiobot.chat.ui.humans import (
    MAX_REPLY_CHARS,
    PipedHuman,
    ReplyCompleter,
    clean_reply,
    history_path,
)

# --------------------------------------------------------------------------- cleaning input


@pytest.mark.parametrize(
    ("raw", "clean"),
    [
        ("  orange   trapezoid \n", "orange trapezoid"),
        ("\x1b[31mred\x1b[0m circle", "red circle"),
        ("blue\x00\x07star", "blue star"),
        ("tab\tseparated", "tab separated"),
        ("\x1b]0;title\x07pink", "pink"),
        ("del\x7fete", "del ete"),
        ("", ""),
    ],
)
def test_clean_reply_removes_escapes_and_controls(raw: str, clean: str) -> None:
    assert clean_reply(raw) == clean


def _piped(data: bytes) -> tuple[PipedHuman, list[str]]:
    notices: list[str] = []
    return PipedHuman(io.BufferedReader(io.BytesIO(data)), notice=notices.append), notices


def test_piped_human_reads_lines_then_ends() -> None:
    human, notices = _piped(b"red circle\n\nit's blue\n")
    texts = []
    while (reply := human.act()) is not None:
        texts.append(reply.text)
    assert texts == ["red circle", "", "it's blue"]
    assert notices == []


def test_piped_human_survives_invalid_utf8() -> None:
    human, _ = _piped(b"re\xff\xfed circle\n")
    reply = human.act()
    assert reply is not None
    assert "\ufffd" in reply.text and reply.text.endswith("d circle")


def test_piped_human_refuses_a_megabyte_line_and_goes_on() -> None:
    big = b"x" * (1 << 20)
    human, notices = _piped(big + b"\nred circle\n")
    reply = human.act()
    assert reply is not None and reply.text == "red circle"
    assert len(notices) == 1 and "too long" in notices[0] and "1,048,577" in notices[0]
    assert human.act() is None


def test_piped_human_refuses_a_long_line_of_many_byte_characters() -> None:
    # Under the byte limit but over the character limit once decoded.
    line = ("é" * (MAX_REPLY_CHARS + 10)).encode()
    human, notices = _piped(line + b"\nok\n")
    reply = human.act()
    assert reply is not None and reply.text == "ok"
    assert len(notices) == 1


def test_piped_human_reads_a_last_line_without_newline() -> None:
    human, _ = _piped(b"green heart")
    reply = human.act()
    assert reply is not None and reply.text == "green heart"
    assert human.act() is None


# --------------------------------------------------------------------------- completion


def _completer() -> ReplyCompleter:
    known = ["pink", "pink star", "star", "green arrow"]
    return ReplyCompleter(
        ["help", "known", "forget", "quit"],
        known=lambda: known,
        vocabulary=lambda: ["pink", "purple", "pentagon", "star"],
        arguments=lambda name: known if name == "forget" else (),
    )


def test_completion_of_commands() -> None:
    assert _completer().candidates("/k") == [("/known", 2)]
    assert _completer().candidates("/") == [
        ("/help", 1),
        ("/known", 1),
        ("/forget", 1),
        ("/quit", 1),
    ]


def test_completion_of_labels_replaces_the_words_typed() -> None:
    got = _completer().candidates("it's a pi")
    assert ("pink", 2) in got and ("pink star", 2) in got
    assert all(label.startswith("pi") for label, _ in got)
    # A known label of two words continues both words typed.
    assert _completer().candidates("green a") == [("green arrow", 7)]


def test_completion_offers_vocabulary_after_known_labels_without_duplicates() -> None:
    got = [label for label, _ in _completer().candidates("p")]
    assert got == ["pink", "pink star", "purple", "pentagon"]


def test_a_command_completes_its_own_arguments_only() -> None:
    got = [label for label, _ in _completer().candidates("/forget p")]
    assert got == ["pink", "pink star"]
    assert _completer().candidates("/FORGET p") == [("pink", 1), ("pink star", 1)]
    assert _completer().candidates("/help ") == []
    assert _completer().candidates("red ") == []


def test_history_lives_in_the_state_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CURIOBOT_STATE_DIR", str(tmp_path / "state"))
    assert state_dir() == tmp_path / "state"
    assert history_path() == tmp_path / "state" / "history"
    assert (tmp_path / "state").is_dir()
    monkeypatch.delenv("CURIOBOT_STATE_DIR")
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "xdg"))
    assert state_dir() == tmp_path / "xdg" / "curiobot"


# --------------------------------------------------------------------------- the oracle human


@dataclass(frozen=True)
class _FakeReply:
    text: str
    outcome: str = "answered"


class _FakeOracle:
    def __init__(self) -> None:
        self.asked: list[str] = []

    def answer(self, question: str) -> _FakeReply:
        self.asked.append(question)
        return _FakeReply(f"answer to {question}")


def test_the_demo_human_answers_the_question_it_heard_and_gives_up_on_repeats() -> None:
    oracle = _FakeOracle()
    notices: list[str] = []
    human = SimulatedHuman(oracle, tries=2, notice=notices.append)  # type: ignore[arg-type]
    assert human.act() is None  # nothing asked yet
    human.observe(RobotLine("known", "I already know pink star."))
    human.observe(RobotLine("question", "What is the label of the object below the star?"))
    first = human.act()
    assert first is not None and first.text.endswith("below the star?")
    human.act()
    third = human.act()
    assert third is not None and third.text == "/skip"
    assert notices and oracle.asked == ["What is the label of the object below the star?"] * 2
    human.observe(RobotLine("question", "What is the color of the star?"))
    again = human.act()
    assert again is not None and again.text == "answer to What is the color of the star?"


def test_the_batch_human_answers_every_time_it_is_asked() -> None:
    oracle = _FakeOracle()
    human = SimulatedHuman(oracle)  # type: ignore[arg-type]
    human.observe(RobotLine("question", "What is the color of the star?"))
    texts = [reply.text for reply in (human.act(), human.act(), human.act()) if reply]
    assert texts == ["answer to What is the color of the star?"] * 3
    assert len(human.replies) == 3


# --------------------------------------------------------------------------- drawing


def test_fit_cells_keeps_the_aspect_and_the_row_limit() -> None:
    assert fit_cells(640, 480, 80, 100) == (80, 60)  # 60 pixel rows = 30 text rows
    cols, px_rows = fit_cells(640, 480, 200, 20)
    assert px_rows == 40 and cols == round(40 * 640 / 480)
    _, odd = fit_cells(100, 33, 10, 100)
    assert odd % 2 == 0


def test_half_blocks_pair_upper_and_lower_pixels() -> None:
    # Top half red, bottom half blue (BGR), 4 x 4: one character row per pixel pair.
    image = np.zeros((4, 4, 3), dtype=np.uint8)
    image[:2] = (0, 0, 255)
    image[2:] = (255, 0, 0)
    rgb = half_block_rows(image, 4, 4)
    assert tuple(rgb[0, 0]) == (255, 0, 0) and tuple(rgb[3, 3]) == (0, 0, 255)


def test_scene_drawing_renders_truecolor_half_blocks() -> None:
    from rich.console import Console

    image = np.full((20, 40, 3), 255, dtype=np.uint8)
    image[10:, :20] = (0, 128, 255)  # orange (BGR) in the lower left quarter
    out = io.StringIO()
    console = Console(file=out, width=40, height=50, color_system="truecolor", force_terminal=True)
    console.print(SceneDrawing(image))
    text = out.getvalue()
    lines = [ln for ln in text.split("\n") if ln]
    assert len(lines) == 10  # 20 pixel rows, two per character
    assert text.count(HALF_BLOCK) == 40 * 10
    assert "38;2;255;128;0" in text  # orange as a 24-bit foreground (upper pixel)
    assert "48;2;255;255;255" in text  # white as a 24-bit background (lower pixel)


# --------------------------------------------------------------------------- files


def test_atomic_write_replaces_whole_and_leaves_no_temp_file(tmp_path: Path) -> None:
    target = tmp_path / "kb.json"
    atomic_write_text(target, "one\n")
    os.chmod(target, 0o640)
    atomic_write_text(target, "two\n")
    assert target.read_text() == "two\n"
    assert target.stat().st_mode & 0o777 == 0o640  # an existing file keeps its mode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kb.json"]


def test_atomic_write_failure_keeps_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "kb.json"
    target.write_text("old\n")

    def broken_replace(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        atomic_write_text(target, "new\n")
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kb.json"]


def test_check_writable_target(tmp_path: Path) -> None:
    check_writable_target(tmp_path / "new.json", "knowledge file")
    with pytest.raises(UsageError, match="does not exist"):
        check_writable_target(tmp_path / "nope" / "kb.json", "knowledge file")
    with pytest.raises(UsageError, match="is a directory"):
        check_writable_target(tmp_path, "log file")


@dataclass(frozen=True)
class _Context:
    def to_json(self) -> list[str]:
        return ["below the cross"]


@dataclass(frozen=True)
class _Query:
    text: str = "What is the color of the object below the cross?"
    type: str = "color"
    target: int = 3
    context: _Context = _Context()
    level: int = 2
    matches: int = 1
    asserted: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class _Selection:
    query: _Query = _Query()
    beta: float = 0.25
    gamma: float = 0.5
    alpha: int = 2
    delta: float = 0.125


def _record(n: int) -> QuestionRecord:
    return QuestionRecord(
        number=n,
        selection=_Selection(),  # type: ignore[arg-type]
        reask=False,
        reply="red",
        parse=None,
        outcome="answered",
        knowledge=41.6666,
        asked_at=1000.0 + n,
        latency=1.23456,
    )


def test_event_log_appends_flushed_rows(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    log = EventLog(path)
    log.on_record(_record(1))
    # Flushed per line: readable before the log is closed.
    rows = [json.loads(x) for x in path.read_text().splitlines()]
    assert rows[0]["question"].startswith("What is the color")
    assert rows[0]["beta"] == 0.25 and rows[0]["latency"] == 1.2346
    log.close()
    again = EventLog(path)
    again.on_record(_record(2))
    again.close()
    assert [json.loads(x)["n"] for x in path.read_text().splitlines()] == [1, 2]


def test_study_log_has_no_scores_and_a_session_id(tmp_path: Path) -> None:
    path = tmp_path / "study.jsonl"
    log = EventLog(path, study=True, session_id="abc123")
    log.on_record(_record(1))
    log.close()
    row = json.loads(path.read_text())
    assert row["session"] == "abc123"
    assert not {"beta", "gamma", "alpha", "delta"} & row.keys()
    assert row["outcome"] == "answered" and row["matches"] == 1


def test_event_log_that_cannot_open_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="cannot open log file"):
        EventLog(tmp_path / "missing" / "log.jsonl")


def _nothing(conversation: object, argument: str) -> None:
    return None


def test_the_registry_lists_commands_in_help_order_and_hides_why_in_study_mode() -> None:
    names = [w.name for w in wordings()]
    assert names == [
        "help", "scene", "known", "why", "point", "skip", "undo", "forget", "save", "quit",
    ]  # fmt: skip
    # Registered in any order, listed in /help order.
    registry = Commands(Command(n, _nothing) for n in reversed(names))
    assert registry.names() == tuple(names)
    assert "why" not in registry.names(study=True)
    assert registry.get("why") is not None and registry.get("dance") is None
    assert "{" not in ui_text.line("saved", path="x")


def test_the_registry_refuses_a_command_twice_or_without_wording() -> None:
    registry = Commands([Command("help", _nothing)])
    with pytest.raises(ValueError, match="two commands"):
        registry.add(Command("help", _nothing))
    with pytest.raises(LookupError, match="no wording"):
        registry.add(Command("dance", _nothing))
    assert registry.arguments("help", None) == ()  # type: ignore[arg-type]


# --------------------------------------------------------------------------- the end


def _summary(**fields: object) -> object:
    from curiobot.chat.messages import Summary

    base = dict(
        questions=3, answered=2, ambiguous=0, dont_know=0, skipped=0, complete=False,
        stop_reason="quit", knowledge=50.0, curve=(0.0,), seconds=12.0,
    )  # fmt: skip
    return Summary(**(base | fields))  # type: ignore[arg-type]


def test_the_summary_says_plainly_what_was_left_open_and_what_needed_pointing() -> None:
    from curiobot.chat.phrases import summary_line

    # A question withdrawn by /undo is the person's doing: nothing is "left".
    undone = summary_line(_summary(unanswered=1, withdrawn=1))  # type: ignore[arg-type]
    assert "left" not in undone and "unanswered" not in undone
    quit_ = summary_line(_summary(unanswered=2, withdrawn=1))  # type: ignore[arg-type]
    assert quit_.endswith("(The question I had just asked was left open.)")
    pointed = summary_line(_summary(pointed=2))  # type: ignore[arg-type]
    assert pointed.endswith("2 questions needed pointing.")
    assert "pointing" not in summary_line(_summary())  # type: ignore[arg-type]
