"""Knowledge files under faults: failed saves, two sessions, files changed underneath, links.

Each test runs a real chat (cli.main, a scripted piped human answering with
the simulated human's replies) and strikes with a fault at a known reply. It
checks what the person is told, the exit status, and the files afterwards.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from _reliability_support import (
    ChatRun,
    dead_pid,
    kb_words,
    learned_words,
    make_read_only,
    oracle_for,
    read_only,
    run_chat,
)

from curiobot.chat.cli import main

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
    """The recovery copies a session wrote for `kb` (in the state folder)."""
    return sorted((Path(os.environ["CURIOBOT_STATE_DIR"]) / "unsaved").glob(f"{kb.stem}-*.json"))


def test_a_failed_save_is_reported_and_the_session_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "kbdir"
    folder.mkdir()
    kb = folder / "kb.json"
    undo: list = []
    try:
        run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3,
                    actions={1: lambda: undo.append(make_read_only(folder))})  # fmt: skip
    finally:
        for u in undo:
            u()
    saved = kb_words(kb)
    failed_at = next(i for i, s in enumerate(run.lines) if s.startswith(f"Could not save to {kb}"))
    assert learned_words(run.lines[:failed_at]) <= saved  # the answer before the fault is kept
    assert sum(s.startswith(f"Could not save to {kb}") for s in run.lines) == 1  # said once ...
    assert f"Still could not save to {kb}." in run.lines  # ... then briefly
    assert not any("is saved in" in s for s in run.lines)  # no false comfort at the end
    missing = learned_words(run.lines) - saved
    assert missing, run.lines  # later answers really did not reach the file ...
    not_saved = [s for s in run.lines if s.startswith(f"NOT SAVED to {kb}: ")]
    assert len(not_saved) == 1 and all(w in not_saved[0] for w in missing)  # ... it says which
    assert run.code == 1
    assert run.err.count("\n") == 1 and run.err.startswith("curiobot: error: NOT SAVED")
    # Nothing is lost: a recovery copy holds every label, and the chat says where it is.
    (copy,) = _recovered(kb)
    assert learned_words(run.lines) <= kb_words(copy)
    assert any(str(copy) in s for s in run.lines)


def test_a_full_disk_is_a_failed_save_and_the_old_file_stays_whole(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    import errno

    from curiobot.chat import safeio

    real = safeio.atomic_write_bytes
    calls = {"n": 0}

    def full_disk(path: Path, data: bytes) -> Path:
        if Path(path).name == "kb.json":
            calls["n"] += 1
            if calls["n"] > 1:
                raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, data)

    monkeypatch.setattr(safeio, "atomic_write_bytes", full_disk)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3)
    assert any(s.startswith(f"Could not save to {kb}: No space left on device") for s in run.lines)
    json.loads(kb.read_text())  # the first save, whole
    assert run.code == 1 and "No space left on device" in run.err


def test_save_happens_before_the_acknowledgement(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    seen: list[tuple[set[str], set[str]]] = []

    def at_each_acknowledgement(line: str) -> None:
        # The moment "Learned: ..." is printed, the file must hold it already.
        if line.startswith("Learned: "):
            seen.append((learned_words([line]), kb_words(kb) if kb.exists() else set()))

    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=6,
                on_line=at_each_acknowledgement)  # fmt: skip
    assert run.code == 0 and len(seen) >= 4
    for acknowledged, on_disk in seen:
        assert acknowledged <= on_disk


def test_a_closed_stdout_loses_no_answer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """`... | curiobot chat --kb F | head -3`: the chat goes on without its output."""
    kb = tmp_path / "kb.json"
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=4,
                close_stdout_after=3)  # fmt: skip
    assert run.out.refused == 1  # one failed write, then no more attempts
    assert len(run.replies) == 4  # every reply was still read ...
    assert len(kb_words(kb)) >= 4  # ... and what they taught is saved
    assert run.code == 0 and "Traceback" not in run.err


def test_a_closed_stdout_through_a_real_pipe(tmp_path: Path) -> None:
    import subprocess
    import sys

    kb = tmp_path / "kb.json"
    exe = Path(sys.executable).with_name("curiobot")
    # Answers that fit scene12's first questions; head keeps 2 lines and leaves.
    script = (
        f"printf 'orange trapezoid\\nred parallelogram\\npurple semicircle\\n' | "
        f"'{exe}' chat --kb '{kb}' | head -2; echo \"status=${{PIPESTATUS[1]}}\""
    )
    env = dict(os.environ, CURIOBOT_STATE_DIR=str(tmp_path / "state"), TMPDIR=str(tmp_path))
    done = subprocess.run(["bash", "-c", script], capture_output=True, text=True, env=env,
                          timeout=120)  # fmt: skip
    assert "status=0" in done.stdout, done.stdout + done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
    assert len(kb_words(kb) - {"white", "black"}) >= 2


# --------------------------------------------------------------------------- sessions


def test_a_second_session_on_the_same_file_is_refused_at_start(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    outcome: dict = {}

    def second_session() -> None:
        # Session B starts while A is waiting for its second reply.
        before = kb.read_bytes()
        capsys.readouterr()
        outcome["code"] = main(["chat", "--kb", str(kb), *SCENE])
        outcome["err"] = capsys.readouterr().err
        outcome["unchanged"] = kb.read_bytes() == before

    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3,
                actions={1: second_session})  # fmt: skip
    assert outcome["code"] == 2 and outcome["unchanged"]
    assert outcome["err"] == (
        f"curiobot: error: knowledge file {kb} is in use by another curiobot session; "
        "wait for it to end, or use another file\n"
    )
    assert run.code == 0 and learned_words(run.lines) <= kb_words(kb)


def test_two_sessions_one_after_the_other_keep_both(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    monkeypatch.chdir(tmp_path)
    a = run_chat(["chat", "--kb", str(kb), "--objects", "8", "--seed", "1", "--knows", ""],
                 capsys, monkeypatch, oracle=oracle_for(8, 1), answers=3)  # fmt: skip
    b = run_chat(["chat", "--kb", str(kb), "--objects", "8", "--seed", "9", "--knows", ""],
                 capsys, monkeypatch, oracle=oracle_for(8, 9), answers=3)  # fmt: skip
    assert a.code == b.code == 0
    assert learned_words(a.lines) | learned_words(b.lines) <= kb_words(kb)


def _add_label(kb: Path, label: str) -> None:
    doc = json.loads(kb.read_text())
    doc["models"].append({"feature": "color", "label": label, "value": [31.0, 42.0, -17.0]})
    kb.write_text(json.dumps(doc))


def test_a_file_changed_under_the_session_is_merged(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3,
                actions={1: lambda: _add_label(kb, "mauve")})  # fmt: skip
    words = kb_words(kb)
    assert "mauve" in words and learned_words(run.lines) <= words
    assert f"{kb} was changed by someone else; I kept their labels too (mauve)." in run.lines
    assert run.code == 0


def test_a_file_truncated_under_the_session_is_not_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3,
                actions={1: lambda: kb.write_bytes(b"")})  # fmt: skip
    assert kb.read_bytes() == b""  # someone else's file: left as they made it
    assert any("is no longer a knowledge file, so I did not overwrite it" in s for s in run.lines)
    assert run.code == 1 and "NOT SAVED" in run.err
    (copy,) = _recovered(kb)
    assert learned_words(run.lines) <= kb_words(copy)


def test_a_file_deleted_under_the_session_is_written_again(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=3,
                actions={2: kb.unlink})  # fmt: skip
    assert f"{kb} had been deleted; I wrote it again with everything I know." in run.lines
    assert learned_words(run.lines) <= kb_words(kb) and run.code == 0


def test_a_symlinked_kb_is_written_through_to_its_target(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = tmp_path / "store" / "real.json"
    real.parent.mkdir()
    link = tmp_path / "kb.json"
    link.symlink_to(real)
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(link)], answers=2)
    assert run.code == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert learned_words(run.lines) <= kb_words(real)
    assert not [p for p in real.parent.iterdir() if p.suffix == ".tmp"]


def test_a_stale_temp_file_is_removed_at_the_next_start(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    # What a save killed mid-write leaves: our marker and the pid of a writer now gone.
    stale = tmp_path / f".kb.json.curiobot-{dead_pid()}-k1ll3d__.tmp"
    stale.write_text('{"half": ')
    # A person's own file of that shape, and a write of a process still running: kept.
    own = tmp_path / ".kb.json.k1ll3d__.tmp"
    own.write_text("mine")
    running = tmp_path / f".kb.json.curiobot-{os.getppid()}-stillgo.tmp"
    running.write_text('{"in progress": ')
    other = tmp_path / f".other.json.curiobot-{dead_pid()}-abcdefgh.tmp"  # not this file's
    other.write_text("x")
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=1)
    assert run.code == 0 and not stale.exists()
    assert own.read_text() == "mine" and running.exists() and other.exists()


def test_read_only_folder_at_start_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    with read_only(folder):
        code = main(["chat", "--kb", str(folder / "kb.json"), *SCENE])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("curiobot: error: ")
    assert str(folder) in err and not any(folder.iterdir())
