"""Hostile files: transcripts, escape sequences, files that are not regular files.

A transcript, a knowledge file or a file name is untrusted input: it must not
write outside the replay's scratch folder, hang the program, reach the
terminal as raw escape codes, or stop the files after it.
"""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path

import pytest

from curiobot.chat.cli import main

ESC = "\x1b"
FAKE = "\x1b[1;1f\x1b[41mFAKE"


def _one_error_line(err: str) -> None:
    assert err.count("\n") == 1 and err.startswith("curiobot: error: "), err
    assert "Traceback" not in err and ESC not in err


def _transcript(folder: Path, name: str, body: str) -> Path:
    path = folder / name
    path.write_text("scene: scene12\n\n" + body, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- transcripts


def test_replay_save_writes_only_inside_its_scratch_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    home = tmp_path / "home"
    home.mkdir()
    bashrc = home / ".bashrc"
    bashrc.write_text("export PS1='$ '\n")
    monkeypatch.setenv("HOME", str(home))
    outside = tmp_path / "outside.json"
    script = _transcript(
        tmp_path,
        "save.txt",
        "robot ~ What is the\n"
        "human: /save ~/.bashrc\n"
        "robot: A replay saves only inside its scratch folder; not saving to ~/.bashrc.\n"
        f"human: /save {outside}\n"
        "human: /save ../../escape.json\n"
        "human: /save inside.json\n"
        "robot ~ Saved what I know to\n"
        "human: /quit\n",
    )
    assert main(["replay", str(script)]) == 0, capsys.readouterr().out
    assert bashrc.read_text() == "export PS1='$ '\n"
    assert not outside.exists() and not (tmp_path.parent / "escape.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["home", "save.txt"]


def test_a_catastrophic_regex_does_not_hang_replay(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = _transcript(tmp_path, "regex.txt", "robot / ^(\\w+\\s?)*$\nhuman: /quit\n")
    done: list[int] = []
    worker = threading.Thread(target=lambda: done.append(main(["replay", str(script)])))
    worker.start()
    worker.join(timeout=60)
    assert done == [1]  # a mismatch (the question ends in "?"), found without hanging
    assert "robot line not found" in capsys.readouterr().out


def test_a_regex_over_its_time_limit_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.chat import transcript

    monkeypatch.setattr(transcript, "REGEX_TIMEOUT", 1e-6)
    # Nested quantifiers with a back reference: work that grows too fast for the limit.
    script = _transcript(tmp_path, "slow.txt", "robot / ^(.+)+(.+)+(.+)+\\3x$\nhuman: /quit\n")
    assert main(["replay", str(script)]) == 2
    captured = capsys.readouterr()
    _one_error_line(captured.err)
    assert "slow.txt:3: the regular expression" in captured.err and "simplify it" in captured.err


def test_one_bad_transcript_does_not_stop_the_others(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = _transcript(tmp_path, "good.txt", "robot ~ What is the\nhuman: /quit\n")
    seed = _transcript(tmp_path, "seed.txt", "human: /quit\nrestart: seed=abc\n")
    negative = tmp_path / "negative.txt"
    negative.write_text("scene: --objects 5 --seed -3\n\nhuman: /quit\n")
    missing_scene = _transcript(tmp_path, "missing.txt", "human: /quit\n")
    missing_scene.write_text("scene: nowhere.json\n\nhuman: /quit\n")
    fifo = tmp_path / "fifo.txt"
    os.mkfifo(fifo)
    files = [seed, negative, missing_scene, fifo, tmp_path / "absent.txt", good]
    assert main(["replay", *map(str, files)]) == 2
    captured = capsys.readouterr()
    out = captured.out.splitlines()
    assert f"PASS {good}" in out
    assert out[-1] == "1 passed, 0 failed, 5 malformed"
    errors = captured.err.splitlines()
    assert len(errors) == 5 and all(e.startswith("curiobot: error: ") for e in errors)
    assert "restart: 'seed:' must be a whole number from 0 up, got 'abc'" in errors[0]
    assert "--seed must not be negative" in errors[1]
    assert "is a FIFO (named pipe), not a regular file" in errors[3]
    assert "Traceback" not in captured.err


def test_replay_reports_transcript_text_terminal_safe(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = _transcript(tmp_path, f"esc{ESC}[2J.txt", f"robot: {FAKE}\nhuman: /quit\n")
    assert main(["replay", str(script)]) == 1
    out = capsys.readouterr().out
    assert ESC not in out
    assert "\\x1b[1;1f\\x1b[41mFAKE" in out  # shown, not obeyed
    assert "FAIL " in out and "\\x1b[2J.txt" in out


# --------------------------------------------------------------------------- escape codes


def _kb_with_label(path: Path, label: str) -> None:
    doc = {
        "format": "curiobot-knowledge",
        "version": 1,
        "models": [{"feature": "color", "label": label, "value": [50.0, 60.0, 40.0]}],
        "objects": [],
    }
    path.write_text(json.dumps(doc))


@pytest.mark.parametrize("command", ["chat", "kb"])
@pytest.mark.parametrize("label", [FAKE, "red\u202etxt.exe", "bell\x07", "line\nbreak"])
def test_labels_with_control_characters_are_refused_at_load(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, label: str
) -> None:
    kb = tmp_path / "kb.json"
    _kb_with_label(kb, label)
    before = kb.read_bytes()
    argv = ["chat", "--kb", str(kb)] if command == "chat" else ["kb", "show", str(kb)]
    assert main(argv) == 2
    captured = capsys.readouterr()
    _one_error_line(captured.err)
    assert "control characters" in captured.err and captured.out == ""
    assert kb.read_bytes() == before


def test_kb_show_prints_file_names_terminal_safe(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    kb = tmp_path / f"kb{ESC}]0;owned{ESC}\\.json"
    _kb_with_label(kb, "crimson")
    assert main(["kb", "show", str(kb)]) == 0
    out = capsys.readouterr().out
    assert ESC not in out and "\\x1b]0;owned" in out and "crimson\tcolor" in out
    assert main(["kb", "show", str(tmp_path / f"missing{ESC}[2J.json")]) == 2
    _one_error_line(capsys.readouterr().err)


def test_chat_output_is_terminal_safe_whatever_the_reply(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from _reliability_support import oracle_for, run_chat

    monkeypatch.chdir(tmp_path)
    run = run_chat(
        ["chat", "--scene", "scene12", "--record", "t.txt"],
        capsys,
        monkeypatch,
        oracle=oracle_for(bundled="scene12"),
        answers=4,
        typed={0: f"{FAKE} circle", 1: f"/forget {FAKE}", 2: f"/{ESC}[2J"},
    )
    assert run.code == 0
    assert not any(ESC in line for line in run.lines)
    assert ESC not in Path("t.txt").read_text()  # the recording holds the cleaned replies


def test_parse_prints_json_that_is_terminal_safe(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    assert main(["parse", f"{FAKE} red circle"]) == 0
    out = capsys.readouterr().out
    assert ESC not in out and json.loads(out)["color"] == "red"


# --------------------------------------------------------------------------- not regular files


def _fails_fast(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    import signal

    def too_slow(signum: int, frame: object) -> None:
        raise TimeoutError("hung instead of refusing")

    previous = signal.signal(signal.SIGALRM, too_slow)
    signal.alarm(30)
    try:
        assert main(argv) == 2
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    err = capsys.readouterr().err
    _one_error_line(err)
    return err


def test_non_regular_knowledge_files_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "kb.fifo"
    os.mkfifo(fifo)
    assert "is a FIFO (named pipe), not a regular file" in _fails_fast(
        ["chat", "--kb", str(fifo)], capsys
    )
    assert "is a character device, not a regular file" in _fails_fast(
        ["chat", "--kb", "/dev/zero"], capsys
    )
    assert "is a character device" in _fails_fast(["kb", "show", "/dev/zero"], capsys)
    assert "is a FIFO" in _fails_fast(["kb", "show", str(fifo)], capsys)
    assert fifo.exists() and not fifo.is_file()


def test_non_regular_transcripts_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    started = time.monotonic()
    assert main(["replay", "/dev/zero"]) == 2
    captured = capsys.readouterr()
    assert "is a character device, not a regular file" in captured.err
    assert time.monotonic() - started < 30  # refused, not read to the end of /dev/zero


def test_kb_start_of_a_transcript_must_be_a_regular_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = tmp_path / "start.txt"
    script.write_text("scene: scene12\nkb-start: /dev/zero\n\nhuman: /quit\n")
    assert main(["replay", str(script)]) == 2
    err = capsys.readouterr().err
    assert "kb-start" in err and "character device" in err


def test_a_deeply_nested_scene_file_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scene = tmp_path / "deep.json"
    scene.write_text("[" * 100_000 + "]" * 100_000)
    for argv in (["chat", "--scene", str(scene)], ["scene", "show", str(scene)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        _one_error_line(err)
        assert "nested too deeply" in err


def test_scene_show_prints_a_scene_files_names_terminal_safe(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from curiobot.scenes.bundled import load_bundled
    from curiobot.scenes.model import save_scene

    path = tmp_path / "scene.json"
    save_scene(load_bundled("scene12"), path)
    doc = json.loads(path.read_text())
    doc["objects"][0]["color"] = FAKE
    path.write_text(json.dumps(doc))
    shown = {"table": "\\x1b[41mFAKE", "json": "\\u001b[41mFAKE"}  # visible, as text
    for form, argv in (("table", ["scene", "show", str(path)]),
                       ("json", ["scene", "show", str(path), "--json"])):  # fmt: skip
        assert main(argv) == 0
        out = capsys.readouterr().out
        assert ESC not in out and shown[form] in out
