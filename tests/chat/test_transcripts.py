"""Transcript replay: the format, mismatches, malformed files, record-then-replay."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from curiobot.chat.cli import main
from curiobot.chat.replay import replay_file
from curiobot.chat.transcript import (
    Mismatch,
    State,
    TranscriptError,
    check_assertion,
    check_block,
    parse_transcript,
)

FIXTURES = Path(__file__).resolve().parents[1] / "transcript_fixtures"
TRANSCRIPTS = Path(__file__).resolve().parents[1] / "transcripts"


def _steps(text: str):
    return parse_transcript(Path("t.txt"), text).steps


def test_block_matching_is_ordered_and_allows_lines_between() -> None:
    steps = _steps("robot: A\nrobot ~ c\nrobot / ^d+$\n")
    assert check_block(Path("t"), steps, ["A", "x", "abc", "ddd"]) is None
    # Order matters: "A" must come before the line containing "c".
    miss = check_block(Path("t"), steps, ["abc", "A", "ddd"])
    assert isinstance(miss, Mismatch) and miss.line == 2


def test_exact_match_is_exact() -> None:
    steps = _steps("robot: What is it?\n")
    assert check_block(Path("t"), steps, ["What is it? "]) is not None
    assert check_block(Path("t"), steps, ["What is it?"]) is None


def test_negated_line_fails_when_said() -> None:
    steps = _steps("robot ! ambiguous\n")
    assert check_block(Path("t"), steps, ["all clear"]) is None
    miss = check_block(Path("t"), steps, ["that was ambiguous"])
    assert miss is not None and "that was ambiguous" in miss.render()


@pytest.mark.parametrize(
    ("line", "state", "ok"),
    [
        ("expect knowledge 50%", State(50.2, frozenset(), 0, 0, False), True),
        ("expect knowledge 50%", State(51.0, frozenset(), 0, 0, False), False),
        ("expect knowledge >= 40%", State(40.0, frozenset(), 0, 0, False), True),
        ("expect knows red octagon", State(0, frozenset({"red octagon"}), 0, 0, False), True),
        ("expect knows red octagon", State(0, frozenset({"red"}), 0, 0, False), False),
        ("expect not knows red", State(0, frozenset({"red"}), 0, 0, False), False),
        ("expect asked 3", State(0, frozenset(), 3, 0, False), True),
        ("expect asked 3 questions", State(0, frozenset(), 4, 0, False), False),
        ("expect no ambiguous question so far", State(0, frozenset(), 3, 1, False), False),
        ("expect complete", State(100, frozenset(), 3, 0, True), True),
    ],
)
def test_assertions(line: str, state: State, ok: bool) -> None:
    (step,) = [s for s in _steps("human: hi\n" + line) if s.kind == "assert"]
    assert (check_assertion(Path("t"), step, state) is None) is ok


def test_header_and_restart_parse() -> None:
    t = parse_transcript(
        Path("t.txt"),
        "scene: --objects 12 --seed 3\nknows:\nseed: 7\nhuman: hi\nrestart: scene=scene20\n",
    )
    assert t.header["scene"] == "--objects 12 --seed 3"
    assert t.header["knows"] == ""
    assert t.header["seed"] == "7"
    assert [s.kind for s in t.steps] == ["human", "restart"]


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("scene: scene12\nhuman: hi\nrobot? what\n", 3),
        ("human: hi\nexpect the moon\n", 2),
        ("seed: x\nhuman: hi\n", 1),
        ("human: hi\nscene: scene20\n", 2),
        ("human: hi\nrobot / (unclosed\n", 2),
        ("human: hi\nrestart: colour=red\n", 2),
    ],
)
def test_malformed_lines_are_named(text: str, line: int) -> None:
    with pytest.raises(TranscriptError, match=rf"t\.txt:{line}: "):
        parse_transcript(Path("t.txt"), text)


def test_wrong_expectation_fails_with_a_diff() -> None:
    result = replay_file(FIXTURES / "wrong_expectation.txt")
    assert not result.ok
    assert "wrong_expectation.txt:4: robot line not found" in result.report
    assert "- expected: What is the label of the purple elephant?" in result.report
    assert "+ actual:   " in result.report and "What is the label of" in result.report


def test_replay_command_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(FIXTURES / "wrong_expectation.txt")]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "- expected:" in out
    assert main(["replay", str(FIXTURES / "malformed.txt")]) == 2
    err = capsys.readouterr().err
    assert "malformed.txt:3:" in err and len(err.strip().splitlines()) == 1
    assert main(["replay", str(FIXTURES / "bad_assertion.txt")]) == 2
    assert main(["replay", str(FIXTURES / "missing.txt")]) == 2


def test_bundled_transcripts_pass_through_the_cli() -> None:
    files = sorted(TRANSCRIPTS.glob("*.txt"))
    assert len(files) >= 8
    exe = Path(sys.executable).with_name("curiobot")
    proc = subprocess.run(
        [str(exe), "replay", *map(str, files)], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("PASS") == len(files)


def test_record_then_replay_round_trip(tmp_path: Path) -> None:
    record = tmp_path / "session.txt"
    kb = tmp_path / "kb.json"
    replies = "orange trapezoid\nwhich one?\nI don't know\nit's a red parallel\nhello\n"
    exe = Path(sys.executable).with_name("curiobot")
    proc = subprocess.run(
        [str(exe), "chat", "--record", str(record), "--kb", str(kb)],
        input=replies,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    text = record.read_text()
    assert "human: orange trapezoid" in text and "robot: What is the" in text
    assert "expect asked" in text
    result = replay_file(record)
    assert result.ok, result.report
    # The recording is a real check: change one robot line and it fails.
    broken = tmp_path / "broken.txt"
    broken.write_text(text.replace("robot: What is the", "robot: What was the", 1))
    assert not replay_file(broken).ok
