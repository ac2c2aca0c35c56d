"""`curiobot parse`: one JSON object for TEXT, one JSON line per stdin line for "-"."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import pytest

from curiobot.chat.cli import main
from curiobot.nlu import MAX_REPLY_CHARS

KEYS = {"intent", "color", "shape", "object", "hedged", "corrected", "new_words", "rejected"}


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def with_stdin(monkeypatch: pytest.MonkeyPatch, data: bytes) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))


def test_single_reply(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(["parse", "It's a GRAY plus"], capsys)
    assert code == 0
    got = json.loads(out)
    assert set(got) >= KEYS
    assert (got["intent"], got["color"], got["shape"], got["object"]) == (
        "answer", "grey", "cross", "grey cross",
    )  # fmt: skip


def test_expect_changes_the_slot(capsys: pytest.CaptureFixture[str]) -> None:
    _, out_color, _ = run_cli(["parse", "chartreuse", "--expect", "color"], capsys)
    _, out_shape, _ = run_cli(["parse", "it's a squiggle", "--expect", "shape"], capsys)
    assert json.loads(out_color)["color"] == "chartreuse"
    assert json.loads(out_shape)["shape"] == "squiggle"
    assert json.loads(out_shape)["new_words"] == ["squiggle"]


def test_bad_expect_is_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["parse", "red", "--expect", "weight"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--expect must be one of object, color, shape, size" in err


def test_stdin_gives_one_line_per_line_empty_ones_included(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    with_stdin(monkeypatch, b"red\n\nwhich one?\r\n   \nno idea")
    code, out, _ = run_cli(["parse", "-", "--expect", "color"], capsys)
    assert code == 0
    lines = [json.loads(line) for line in out.splitlines()]
    assert [x["intent"] for x in lines] == ["answer", "none", "clarify", "none", "dont_know"]
    assert lines[0]["color"] == "red"


def test_stdin_invalid_utf8_does_not_crash(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    with_stdin(monkeypatch, b"\xff\xfe\xfa\n\xc3( blue\nred\x80 star\n")
    code, out, err = run_cli(["parse", "-"], capsys)
    assert code == 0
    lines = [json.loads(line) for line in out.splitlines()]
    assert len(lines) == 3
    assert lines[0]["intent"] == "none"
    assert lines[1]["color"] == "blue"
    assert (lines[2]["color"], lines[2]["shape"]) == ("red", "star")
    assert "Traceback" not in err


def test_stdin_megabyte_line_is_refused_with_a_message(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    with_stdin(monkeypatch, b"red " * 262_144 + b"\nblue heart\n")
    code, out, err = run_cli(["parse", "-"], capsys)
    assert code == 0
    first, second = (json.loads(line) for line in out.splitlines())
    assert first["too_long"] is True and first["intent"] == "none"
    assert (second["color"], second["shape"]) == ("blue", "heart")
    assert "line 1" in err and str(MAX_REPLY_CHARS) in err


def test_single_text_too_long_is_refused_with_a_message(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_cli(["parse", "x" * (MAX_REPLY_CHARS + 1)], capsys)
    assert code == 0
    assert json.loads(out)["too_long"] is True
    assert "not parsed" in err


def test_subprocess_pipe_end_to_end() -> None:
    """The real console entry point, with a pipe, bad bytes and a blank line."""
    proc = subprocess.run(
        [sys.executable, "-m", "curiobot.chat", "parse", "-", "--expect", "object"],
        input=b"a teal blob\n\n\xffquit\nnot a red circle, a red oval\n",
        capture_output=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr.decode(errors="replace")
    lines = [json.loads(line) for line in proc.stdout.decode().splitlines()]
    assert [x["intent"] for x in lines] == ["answer", "none", "quit", "answer"]
    assert lines[0]["object"] == "teal blob"
    assert lines[3]["object"] == "red oval" and lines[3]["corrected"] is True
    assert proc.stderr == b""
