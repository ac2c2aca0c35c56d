"""One rule for every output (chat.outputs): writes that would collide are refused.

- /save onto a file another session holds (its --kb, its --record) is refused,
  and that session keeps every label it saved.
- /save onto a file this session writes later (--record, the pictures of
  --png, its marked picture) or reads (--scene) is refused, naming which.
- A session whose --record or --png is a file another session holds stops at
  its start with one line.
- The temp folder a SIGKILLed session leaves is removed at the next start,
  recognised by our marker and its dead owner; nothing else in $TMPDIR is.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from _reliability_support import (
    QUESTION,
    ChatRun,
    dead_pid,
    kb_words,
    learned_words,
    oracle_for,
    run_chat,
    shared_zygote,
    spawn_env,
    wait_for,
)

SCENE = ["--objects", "8", "--seed", "3", "--knows", ""]


def _chat(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    **kw: Any,
) -> ChatRun:
    monkeypatch.chdir(tmp_path)
    return run_chat(["chat", *SCENE, *argv], capsys, monkeypatch, oracle=oracle_for(8, 3), **kw)


def _other_session(tmp_path: Path, argv: list[str], replies: str) -> subprocess.CompletedProcess:
    """A second, real `curiobot chat` in another process, while the first one waits."""
    env = dict(os.environ, CURIOBOT_STATE_DIR=str(tmp_path / "state2"), TMPDIR=str(tmp_path))
    return subprocess.run(
        [sys.executable, "-m", "curiobot", "chat", "--objects", "8", "--seed", "9",
         "--knows", "", *argv],
        input=replies, capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300,
    )  # fmt: skip


def test_save_onto_a_file_another_session_holds_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "a.json"
    other: list[subprocess.CompletedProcess] = []

    def session_b() -> None:  # while session A waits for its third reply
        other.append(_other_session(tmp_path, [], "red circle\n/save a.json\n/save r.txt\n"))

    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb), "--record", "r.txt"],
                answers=5, actions={2: session_b})  # fmt: skip
    (b,) = other
    assert b.returncode == 0, b.stderr
    assert f"Not saving to {kb.name}: it is in use by another curiobot session" in b.stdout
    assert "Not saving to r.txt: it is in use by another curiobot session" in b.stdout
    assert run.code == 0
    # A kept everything it learned and saved: B wrote nothing over it.
    assert learned_words(run.lines) <= kb_words(kb)
    assert Path(tmp_path / "r.txt").read_text().startswith("# Recorded by curiobot")


def test_outputs_another_session_holds_are_refused_at_the_start(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "a.json"
    other: list[subprocess.CompletedProcess] = []

    def sessions() -> None:
        other.append(_other_session(tmp_path, ["--record", "a.json"], ""))
        other.append(_other_session(tmp_path, ["--png", "p-known.png"], ""))
        other.append(_other_session(tmp_path, ["--log", "r.txt"], ""))

    run = _chat(tmp_path, capsys, monkeypatch,
                ["--kb", str(kb), "--record", "r.txt", "--png", "p.png"], answers=3,
                actions={1: sessions})  # fmt: skip
    assert run.code == 0
    for done, what in zip(other, ("a.json", "p-known.png", "r.txt"), strict=True):
        assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
        assert f"{what} is in use by another curiobot session" in done.stderr
    assert learned_words(run.lines) <= kb_words(kb)


@pytest.mark.parametrize(
    ("argv", "target", "option"),
    [
        (["--record", "r.txt"], "r.txt", "--record"),
        (["--png", "p.png"], "p-known.png", "--png (labeled copy)"),
        (["--png", "p.png"], "p-marked.png", "--png (marked copy)"),
        (["--png", "p.png"], "p.png", "--png"),
        (["--kb", "k.json", "--record", "r.txt"], "r.kb.json", "--record (knowledge copy)"),
        (["--log", "log.jsonl"], "log.jsonl", "--log"),
    ],
)
def test_save_onto_a_file_this_session_writes_is_refused(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    target: str,
    option: str,
) -> None:
    run = _chat(tmp_path, capsys, monkeypatch, argv, answers=4,
                typed={1: f"/save {target}", 2: "/point"})  # fmt: skip
    assert run.code == 0
    refusal = f"Not saving to {target}: this session uses it already ({option}); "
    assert refusal + "choose another file." in run.lines
    assert not any(s.startswith("Saved what I know to") for s in run.lines)
    if target == "r.txt":  # what the session wrote there is its own
        assert (tmp_path / target).read_text().startswith("# Recorded by curiobot")


def test_save_onto_an_input_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.model import save_scene

    monkeypatch.chdir(tmp_path)
    save_scene(scene_for_seed(8, 3), tmp_path / "s.json")
    before = (tmp_path / "s.json").read_bytes()
    run = run_chat(["chat", "--scene", "s.json", "--knows", ""], capsys, monkeypatch,
                   oracle=oracle_for(8, 3), answers=2, typed={0: "/save s.json"})  # fmt: skip
    assert "Not saving to s.json: this session uses it already (--scene); choose another file." in (
        run.lines
    )
    assert (tmp_path / "s.json").read_bytes() == before


def test_save_to_a_file_of_nobody_is_written_under_its_lock(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    run = _chat(tmp_path, capsys, monkeypatch, [], answers=3, typed={2: "/save mine.json"})
    assert f"Saved what I know to {Path('mine.json')}." in run.lines
    assert learned_words(run.lines) <= kb_words(tmp_path / "mine.json")
    assert (tmp_path / ".mine.json.lock").exists()  # taken for the write, released after


# --------------------------------------------------------------------------- temp folders


def _first_question(path: Path) -> bool:
    return path.exists() and QUESTION in path.read_text(errors="replace")


def test_a_sigkilled_sessions_temp_folder_goes_at_the_next_start(tmp_path: Path) -> None:
    zygote = shared_zygote()
    fifo = tmp_path / "in"
    os.mkfifo(fifo)
    out = tmp_path / "out.txt"
    pid = zygote.spawn(["chat", *SCENE], tmp_path, spawn_env(tmp_path), stdin=fifo, stdout=out,
                       stderr=tmp_path / "err.txt")  # fmt: skip
    writer = open(fifo, "w")  # noqa: SIM115  (held open so that the chat waits for a reply)
    try:
        assert wait_for(lambda: _first_question(out), 60)
        left = list(tmp_path.glob("curiobot-*"))
        assert len(left) == 1 and (left[0] / "scene.png").exists()
        os.kill(pid, signal.SIGKILL)
        assert zygote.wait(pid) == -signal.SIGKILL
    finally:
        writer.close()
    assert left[0].exists()  # nothing could remove it ...
    # ... but ours, of a dead owner, it goes at the next start; nothing else does.
    mine = tmp_path / "curiobot-mine"
    mine.mkdir()  # a person's folder of that name, unmarked
    alive = tmp_path / "curiobot-alive"
    alive.mkdir()
    mark = {"curiobot": "scratch", "pid": os.getpid(), "started": None}
    (alive / ".curiobot-owner").write_text(json.dumps(mark))
    other = tmp_path / "curiobot-other"
    other.mkdir()
    (other / ".curiobot-owner").write_text(json.dumps({"pid": dead_pid()}))  # not our marker
    pid = zygote.spawn(["chat", *SCENE], tmp_path, spawn_env(tmp_path),
                       stdout=tmp_path / "o2.txt", stderr=tmp_path / "e2.txt")  # fmt: skip
    assert zygote.wait(pid) == 0, (tmp_path / "e2.txt").read_text()
    assert not left[0].exists()
    assert mine.exists() and alive.exists() and other.exists()
    assert not [p for p in tmp_path.glob("curiobot-*") if p not in (mine, alive, other)]


def test_an_unmarked_or_foreign_folder_is_never_removed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    dead = tmp_path / "curiobot-dead"
    dead.mkdir()
    (dead / ".curiobot-owner").write_text(
        json.dumps({"curiobot": "scratch", "pid": dead_pid(), "started": 1})
    )
    link = tmp_path / "curiobot-link"
    link.symlink_to(dead)
    run = _chat(tmp_path, capsys, monkeypatch, [], answers=1)
    assert run.code == 0
    assert not dead.exists() and link.is_symlink()  # the link itself is left alone


def test_a_replay_leaves_no_folder_and_removes_a_killed_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import tempfile

    from curiobot.chat.cli import main

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    killed = tmp_path / "curiobot-replay-killed"  # what a SIGKILLed replay leaves
    killed.mkdir()
    mark = {"curiobot": "scratch", "pid": dead_pid(), "started": None}
    (killed / ".curiobot-owner").write_text(json.dumps(mark))
    transcript = Path(__file__).resolve().parents[1] / "transcripts" / "dont_know.txt"
    main(["replay", str(transcript)])
    capsys.readouterr()
    assert not list(tmp_path.glob("curiobot-*"))
