"""Inputs that used to end in a traceback, the log on a full disk, /forget, and temp folders.

Bad input is one line and exit 2; a fault in a side file (the log) is a
warning and the session goes on, without losing the answer being logged.
"""

from __future__ import annotations

import errno
import json
import tempfile
from pathlib import Path

import pytest
from _reliability_support import kb_words, learned_words, oracle_for, run_chat

from curiobot.chat.cli import main
from curiobot.chat.conversation import QuestionRecord


def _exit_status(argv: list[str]) -> int:
    """main's return value, or the status of argparse's exit for bad options."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _one_line(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert _exit_status(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("curiobot"), err
    assert message in err and "Traceback" not in err, err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["scene", "new", "--objects", "5", "--seed", "-1", "--out", "x.json"],
         "a seed must not be negative, got -1"),
        (["chat", "--objects", "5", "--seed", "-7"], "a seed must not be negative, got -7"),
        (["chat", "--objects", "5", "--seed", "2.5"], "expected a whole number, got '2.5'"),
        (["chat", "--oracle", "--pace", "inf"], "--pace must be a number of seconds from 0 to 60"),
        (["chat", "--oracle", "--pace", "nan"], "--pace must be a number of seconds from 0 to 60"),
        (["chat", "--oracle", "--pace", "-1"], "--pace must be a number of seconds from 0 to 60"),
    ],
)  # fmt: skip
def test_bad_numbers_are_one_line_errors(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    _one_line(capsys, argv, message)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("seed: -4", "'seed:' must be a whole number from 0 up, got '-4'"),
        ("seed: ²", "'seed:' must be a whole number from 0 up, got '²'"),
        ("scene: --objects 5 --seed -2", "--seed must not be negative, got -2"),
        ('scene: --objects "5', "scene must be a name, a file or '--objects N --seed S'"),
        ("max-level: 9", "--max-level must be 1, 2 or 3"),
    ],
)
def test_bad_transcript_headers_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], header: str, message: str
) -> None:
    script = tmp_path / "t.txt"
    script.write_text(f"{header}\n\nhuman: /quit\n", encoding="utf-8")
    assert main(["replay", str(script)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err, err


def test_a_restart_with_a_bad_seed_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    script = tmp_path / "t.txt"
    script.write_text("scene: scene12\n\nhuman: /quit\nrestart: seed=abc\nhuman: /quit\n")
    assert main(["replay", str(script)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"curiobot: error: {script}:4: restart: 'seed:' must be a whole number from 0 up, "
        "got 'abc'\n"
    )


def _kb_doc(**models: list[float]) -> dict:
    return {
        "format": "curiobot-knowledge",
        "version": 1,
        "models": [{"feature": f, "label": f"x{i}", "value": v} for i, (f, v) in
                   enumerate(models.items())],
        "objects": [],
    }  # fmt: skip


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        (_kb_doc(color=[50.0, 10.0]), "has a color vector of 2 numbers, but this scene's values"),
        (_kb_doc(shape=[1.0, 2.0, 3.0]), "has a shape vector of 3 numbers"),
        ({"format": "curiobot-knowledge", "version": 1, "models": [
            {"feature": "color", "label": "a", "value": [1.0, 2.0, 3.0]},
            {"feature": "color", "label": "b", "value": [1.0, 2.0]}]},
         "model 1 ('b') has a color vector of 2 numbers, but model 0 ('a') have 3"),
    ],
)  # fmt: skip
def test_knowledge_vectors_of_the_wrong_length(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], doc: dict, message: str
) -> None:
    kb = tmp_path / "kb.json"
    kb.write_text(json.dumps(doc))
    before = kb.read_bytes()
    _one_line(capsys, ["chat", "--kb", str(kb)], message)
    assert kb.read_bytes() == before
    assert {p.name for p in tmp_path.iterdir()} <= {".kb.json.lock", "kb.json"}


@pytest.mark.parametrize("command", ["chat", "kb"])
def test_deeply_nested_json_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    kb = tmp_path / "kb.json"
    kb.write_text("[" * 100_000 + "]" * 100_000)
    argv = ["chat", "--kb", str(kb)] if command == "chat" else ["kb", "show", str(kb)]
    _one_line(capsys, argv, "nested too deeply to be a knowledge file")


# --------------------------------------------------------------------------- the log


def test_the_log_on_a_full_disk_warns_and_the_session_goes_on(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    monkeypatch.chdir(tmp_path)
    run = run_chat(
        ["chat", "--objects", "8", "--seed", "3", "--knows", "", "--kb", str(kb),
         "--log", "/dev/full"],
        capsys, monkeypatch, oracle=oracle_for(8, 3), answers=4,
    )  # fmt: skip
    warnings = [s for s in run.lines if s.startswith("Could not write to the log /dev/full")]
    assert len(warnings) == 1 and "No space left on device" in warnings[0]
    assert len(run.replies) == 4  # the session went on
    assert learned_words(run.lines) <= kb_words(kb)  # and lost no answer
    assert any(s.startswith("NOT WRITTEN to the log /dev/full: ") for s in run.lines)
    assert run.code == 1 and "NOT WRITTEN to the log" in run.err and run.err.count("\n") == 1


def _record(n: int) -> QuestionRecord:
    from types import SimpleNamespace

    query = SimpleNamespace(
        text="What is the color of the star?",
        type="color",
        target=1,
        context=SimpleNamespace(to_json=list),
        level=1,
        matches=1,
        asserted=(),
    )
    selection = SimpleNamespace(query=query, beta=0.5, gamma=0.5, alpha=1, delta=0.25)
    return QuestionRecord(n, selection, False, "red", None, "answered", 10.0, 1.0, 0.5)  # type: ignore[arg-type]  # fmt: skip


def test_log_rows_refused_by_a_full_disk_are_written_when_it_has_room(tmp_path: Path) -> None:
    from curiobot.chat.persistence import EventLog

    path = tmp_path / "log.jsonl"
    notices: list[str] = []
    log = EventLog(path, notice=notices.append)
    real = log._file
    assert real is not None

    class Filling:
        """A file on a disk that fills up, then gets room again."""

        full = True

        def write(self, data: bytes) -> int:
            if self.full:
                # Half a row gets through, then the disk is full.
                if not getattr(self, "half", False):
                    self.half = True
                    return real.write(data[: len(data) // 2])
                raise OSError(errno.ENOSPC, "No space left on device")
            return real.write(data)

        def close(self) -> None:
            real.close()

    disk = Filling()
    log._file = disk  # type: ignore[assignment]
    log.on_record(_record(1))
    log.on_record(_record(2))
    assert log.unwritten == 2 and len(notices) == 1
    disk.full = False
    log.on_record(_record(3))
    log.close()
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r["n"] for r in rows] == [1, 2, 3]  # whole, in order, none twice
    assert log.unwritten == 0


# --------------------------------------------------------------------------- /forget


def test_forget_of_a_two_word_label_and_of_white(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    run = run_chat(
        ["chat", "--scene", "scene12", "--record", "t.txt", "--kb", "kb.json"],
        capsys,
        monkeypatch,
        oracle=oracle_for(bundled="scene12"),
        answers=4,  # no answer after the last /forget, which could teach "pink" again
        typed={0: "/forget pink star", 1: "/forget white", 2: "/forget WHITE  ", 3: "/forget pink"},
    )
    assert run.code == 0, run.err
    assert '"pink star" is made of "pink" and "star"; /forget one of those instead.' in run.lines
    assert run.lines.count('I knew "white" from the start, so I keep it.') == 2
    assert any(s.startswith('Forgot "pink"') for s in run.lines)
    recorded = Path("t.txt").read_text()  # the session ended normally: its transcript is there
    assert "human: /forget pink star" in recorded
    words = kb_words(Path("kb.json"))
    assert "white" in words and "pink" not in words and "star" in words
    from curiobot.chat.replay import replay_file

    assert replay_file("t.txt").ok  # and it replays green


def test_tab_completion_after_forget_offers_only_what_can_be_forgotten() -> None:
    import io

    from curiobot.chat.session import ChatOptions, build_session
    from curiobot.chat.ui.humans import ReplyCompleter

    session = build_session(
        ChatOptions(knows="pink star"),
        stdin=io.BufferedReader(io.BytesIO(b"")),
        stdout=io.StringIO(),
        interactive=False,
    )
    conversation = session.conversation
    # The registry's /forget: not white and black, not "pink star" (its parts are).
    offered = conversation.commands.arguments("forget", conversation)
    assert sorted(offered) == ["pink", "star"]
    known = ["black", "pink", "pink star", "star", "white"]
    completer = ReplyCompleter(
        conversation.commands.names(),
        known=lambda: known,
        arguments=lambda name: conversation.commands.arguments(name, conversation),
    )
    assert [c for c, _ in completer.candidates("/forget p")] == ["pink"]
    assert [c for c, _ in completer.candidates("/forget w")] == []
    assert completer.candidates("/skip p") == []


# --------------------------------------------------------------------------- temp folders


def test_the_sessions_temp_folder_is_removed_at_exit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    seen: list[list[Path]] = []
    run = run_chat(
        ["chat", "--point", "--scene", "scene12"],  # --point draws into a temp folder
        capsys,
        monkeypatch,
        oracle=oracle_for(bundled="scene12"),
        answers=3,
        typed={1: "/known"},
        actions={2: lambda: seen.append(list(tmp_path.glob("curiobot-*/*.png")))},
    )
    assert run.code == 0
    assert seen and seen[0]  # the pictures were there during the session ...
    assert not list(tmp_path.glob("curiobot-*"))  # ... and went with it


def test_knowledge_files_with_the_earlier_shape_descriptors_still_load() -> None:
    # Files written before the 21-feature descriptor hold ten features per shape;
    # after a session they hold both lengths. Perception compares both, so both load.
    from curiobot.chat.persistence import check_fits
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.core.memory import Memory, Model
    from curiobot.scenes.bundled import load_bundled
    from curiobot.scenes.perception import canonical_shape_descriptor, perceive
    from curiobot.scenes.render import render

    perceived = perceive(render(load_bundled("scene12")))
    star = canonical_shape_descriptor("star")
    old = Memory((Model("shape", "star", star[:10]),))
    mixed = Memory(
        (
            Model("shape", "star", star[:10]),
            Model("shape", "moon", canonical_shape_descriptor("moon")),
        )
    )
    for memory in (old, mixed):
        check_fits(memory, Path("kb.json"), perceived)
        kb = KnowledgeBase.from_scene(perceived, knows="", memory=memory)
        assert "star" in {kb.feature_label(o.id, "shape") for o in perceived.objects}
    with pytest.raises(KnowledgeError, match="vector of 7 numbers"):
        check_fits(Memory((Model("shape", "star", star[:7]),)), Path("kb.json"), perceived)
