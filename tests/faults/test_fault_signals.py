"""Signals at the moments that matter: during a save, at the prompt, after a batch is done.

Every signal here is sent at a known point of the program (from inside the
write a save makes, from the prompt once it shows, right after results.json
is in place), never after a guessed delay, so each test checks one moment.

- A SIGINT or SIGTERM that comes while the --kb file is saved waits for the
  save (`interrupts.deferred`): the answer being saved reaches the file, the
  session ends (130 or 143), and it never says "saved" of a save that did not
  complete.
- SIGTERM at the terminal prompt is exit 143, an outside SIGINT there 130,
  and Ctrl-C typed at the prompt ends the session like /quit (exit 0).
- A signal once a batch's results.json is committed is ignored: exit 0 and
  the results whole, also in the last moments before the program exits.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from _reliability_support import (
    ChatRun,
    kb_words,
    learned_words,
    oracle_for,
    run_chat,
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


def _recovered(kb: Path) -> list[Path]:
    return sorted((Path(os.environ["CURIOBOT_STATE_DIR"]) / "unsaved").glob(f"{kb.stem}-*.json"))


def _signal_in_kb_writes(
    monkeypatch: pytest.MonkeyPatch, kb: Path, at: int, sig: int
) -> dict[str, int]:
    """Send `sig` to this process from inside the `at`-th write of `kb`, before its bytes."""
    from curiobot.chat import safeio

    real = safeio.atomic_write_bytes
    calls = {"n": 0}

    def write(path: Path, data: bytes) -> Path:
        if Path(path).name == kb.name:
            calls["n"] += 1
            if calls["n"] == at:
                signal.raise_signal(sig)  # mid-save: held back until the save is whole
        return real(path, data)

    monkeypatch.setattr(safeio, "atomic_write_bytes", write)
    return calls


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_a_kb_save_waits_for_it(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    sig: int,
    status: int,
) -> None:
    kb = tmp_path / "big.json"
    _signal_in_kb_writes(monkeypatch, kb, at=3, sig=sig)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=6)
    assert run.code == status, (run.err, run.lines[-4:])
    acknowledged = learned_words(run.lines)
    saved = kb_words(kb)
    assert acknowledged <= saved
    # The third reply's answer was being saved: it is in the file, though never acknowledged.
    assert len(run.replies) == 3 and set(run.replies[2].split()) & (saved - acknowledged)
    assert f"What I know is saved in {kb}." in run.lines  # and that is true
    assert "NOT SAVED" not in run.err and not _recovered(kb)
    assert "Traceback" not in run.err


def test_a_signal_before_the_save_began_is_saved_at_the_end(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The answer is in memory, its save never started: the end saves it, then says so."""
    from curiobot.chat.interrupts import Terminated
    from curiobot.chat.persistence import KnowledgeFile

    kb = tmp_path / "kb.json"
    real = KnowledgeFile.save
    calls = {"n": 0}

    def save(self: KnowledgeFile, memory: Any) -> Any:
        calls["n"] += 1
        if calls["n"] == 3:
            raise Terminated  # the signal struck just before this save
        return real(self, memory)

    monkeypatch.setattr(KnowledgeFile, "save", save)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=6)
    assert run.code == 143
    assert learned_words(run.lines) <= kb_words(kb)
    assert set(run.replies[2].split()) & (kb_words(kb) - learned_words(run.lines))
    assert f"What I know is saved in {kb}." in run.lines


def test_a_save_that_could_not_complete_is_never_said_to_be_saved(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Interrupted before its save, and the disk full at the end: NOT SAVED, and a recovery file."""
    import errno

    from curiobot.chat import safeio
    from curiobot.chat.interrupts import Terminated
    from curiobot.chat.persistence import KnowledgeFile

    kb = tmp_path / "kb.json"
    real_save, real_write = KnowledgeFile.save, safeio.atomic_write_bytes
    state = {"saves": 0, "full": False}

    def save(self: KnowledgeFile, memory: Any) -> Any:
        state["saves"] += 1
        if state["saves"] == 3:
            state["full"] = True
            raise Terminated
        return real_save(self, memory)

    def write(path: Path, data: bytes) -> Path:
        if state["full"] and Path(path).name == kb.name:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(path, data)

    monkeypatch.setattr(KnowledgeFile, "save", save)
    monkeypatch.setattr(safeio, "atomic_write_bytes", write)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=6)
    assert run.code == 143
    assert not any(s.startswith("What I know is saved") for s in run.lines)
    assert run.err.startswith(f"curiobot: error: NOT SAVED to {kb}: ") and run.err.count("\n") == 1
    (copy,) = _recovered(kb)
    assert set(run.replies[2].split()) & kb_words(copy)
    assert learned_words(run.lines) <= kb_words(kb)  # what was acknowledged is in the file


def test_a_second_signal_while_the_session_winds_up_waits_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """SIGTERM, then SIGINT during the end's own save: the transcript and the file are kept."""
    from curiobot.chat.persistence import KnowledgeFile

    kb, record = tmp_path / "kb.json", tmp_path / "session.txt"
    _signal_in_kb_writes(monkeypatch, kb, at=3, sig=signal.SIGTERM)
    real = KnowledgeFile.save
    calls = {"n": 0}

    def save(self: KnowledgeFile, memory: Any) -> Any:
        calls["n"] += 1
        if calls["n"] == 4:  # the end's save, after the first signal
            signal.raise_signal(signal.SIGINT)
        return real(self, memory)

    monkeypatch.setattr(KnowledgeFile, "save", save)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb), "--record", str(record)],
                answers=6)  # fmt: skip
    assert run.code in (130, 143) and "Traceback" not in run.err
    assert learned_words(run.lines) <= kb_words(kb)
    assert record.read_text().startswith("# Recorded by curiobot chat --record")
    assert f"What I know is saved in {kb}." in run.lines


class _SignalsInDel:
    """An object whose finaliser sends a signal: its handler then runs inside __del__."""

    def __init__(self, sig: int) -> None:
        self.sig = sig

    def __del__(self) -> None:
        signal.raise_signal(self.sig)


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_inside_a_finaliser_is_not_lost(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    sig: int,
    status: int,
) -> None:
    """Python drops an exception raised in __del__ ("Exception ignored in ..."): the
    signal is sent again once the finaliser has returned, and the session ends."""
    import time

    kb = tmp_path / "kb.json"

    def strike() -> None:
        _SignalsInDel(sig)  # dropped at once: its __del__ runs here
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # the signal again, a moment later, lands here
            time.sleep(0.005)
        raise AssertionError("the signal was lost")

    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=6, actions={2: strike})
    assert run.code == status, run.err
    assert "Exception ignored" not in run.err and "Traceback" not in run.err
    assert len(run.replies) == 2 and learned_words(run.lines) <= kb_words(kb)
    assert f"What I know is saved in {kb}." in run.lines


# --------------------------------------------------------------------------- the prompt


def _pty_chat(tmp_path: Path, send: Callable[[int, int], None]) -> tuple[int, str]:
    """`curiobot chat` in a pseudo-terminal; `send(pid, fd)` strikes once the prompt shows."""
    import pty
    import select
    import time

    env = dict(os.environ, CURIOBOT_STATE_DIR=str(tmp_path / "state"), TMPDIR=str(tmp_path),
               TERM="xterm", CURIOBOT_GRAPHICS="off", COLUMNS="100", LINES="40")  # fmt: skip
    exe = [sys.executable, "-m", "curiobot", "chat", "--kb", str(tmp_path / "kb.json"),
           "--no-color"]  # fmt: skip
    pid, fd = pty.fork()
    if pid == 0:  # the child: the terminal's program
        os.chdir(tmp_path)
        os.execve(sys.executable, exe, env)
    seen = b""
    struck = False
    deadline = time.monotonic() + 120
    status = None
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(fd, 65536)
            except OSError:
                chunk = b""
            if chunk:
                seen += chunk
                if not struck and "you ›".encode() in seen:
                    struck = True
                    send(pid, fd)
                if chunk.find(b"\x1b[6n") >= 0:  # the prompt asks where the cursor is
                    os.write(fd, b"\x1b[1;1R")
                continue
        done, raw = os.waitpid(pid, os.WNOHANG)
        if done:
            status = os.waitstatus_to_exitcode(raw)
            break
    else:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise AssertionError(f"the chat did not end: {seen[-500:]!r}")
    with_rest = seen.decode("utf-8", errors="replace")
    os.close(fd)
    assert status is not None
    return status, with_rest


@pytest.mark.parametrize(
    ("what", "status"), [("SIGTERM", 143), ("SIGINT", 130), ("Ctrl-C", 0), ("Ctrl-D", 0)]
)
def test_the_prompt_ends_as_the_readme_says(tmp_path: Path, what: str, status: int) -> None:
    def send(pid: int, fd: int) -> None:
        if what == "SIGTERM":
            os.kill(pid, signal.SIGTERM)
        elif what == "SIGINT":
            os.kill(pid, signal.SIGINT)
        else:
            os.write(fd, b"\x03" if what == "Ctrl-C" else b"\x04")

    code, screen = _pty_chat(tmp_path, send)
    assert code == status, screen[-800:]
    assert "Traceback" not in screen
    assert "Done: " in screen  # wound up either way, knowledge saved
    assert json.loads((tmp_path / "kb.json").read_text())["format"] == "curiobot-knowledge"


# --------------------------------------------------------------------------- a finished batch

_AFTER_COMMIT = r"""
import os, pathlib, signal, sys

point, out = sys.argv[1], sys.argv[2]
import curiobot.chat.batch.store as store
from curiobot.chat.cli import main

real_replace = pathlib.Path.replace

def replace(self, target):
    done = real_replace(self, target)
    if point == "in-commit" and pathlib.Path(target).name == "results.json":
        os.kill(os.getpid(), signal.SIGTERM)
    return done

pathlib.Path.replace = replace
real_commit = store.commit_staged

def commit(*args):
    done = real_commit(*args)
    if point == "after-commit":
        os.kill(os.getpid(), signal.SIGINT)
    return done

store.commit_staged = commit
sys.argv = ["curiobot", "batch", "--scenes", "1", "--objects", "5", "--strategies", "proposed",
            "--out", out, "--no-plots", "--quiet"]
code = main()
if point == "at-exit":
    os.kill(os.getpid(), signal.SIGTERM)
sys.exit(code)
"""


@pytest.mark.parametrize("point", ["in-commit", "after-commit", "at-exit"])
def test_a_signal_once_results_json_is_committed_is_ignored(tmp_path: Path, point: str) -> None:
    out = tmp_path / "out"
    env = dict(os.environ, CURIOBOT_STATE_DIR=str(tmp_path / "state"), TMPDIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", _AFTER_COMMIT, point, str(out)], env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "interrupted" not in done.stderr and "Traceback" not in done.stderr
    assert len(json.loads((out / "results.json").read_text())["runs"]) == 1
    assert not (out / "results.partial.json").exists()
