"""Knowledge files, resuming, `curiobot kb show`, and bad input to `curiobot chat`.

Bad input must give one clear line and exit code 2 (or a message and the
session goes on), never a traceback; a corrupt or unreadable knowledge file
must never be overwritten. Most cases run in-process through cli.main, which
is what the console script calls; a few run the installed script itself.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import signal
from pathlib import Path

import numpy as np
import pytest
from chat_driver import PipedChat, chat_env, run_curiobot, said

from curiobot.chat.cli import main
from curiobot.chat.cli.kb import rows_of
from curiobot.chat.sim.oracle import Oracle
from curiobot.core.memory import Memory
from curiobot.scenes.bundled import load_bundled
from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.model import save_scene
from curiobot.scenes.perception import perceive
from curiobot.scenes.render import render, write_png


def _fails_with(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err  # one line
    assert err.startswith("curiobot: error: ") and message in err, err
    assert "Traceback" not in err


def _teach(tmp_path: Path, scene: str, kb: Path, answers: int) -> list[str]:
    """Answer `answers` questions on a bundled scene with the oracle; the chat's lines."""
    oracle = Oracle(load_bundled(scene), np.random.default_rng(1))
    chat = PipedChat(["chat", "--scene", scene, "--kb", str(kb)], tmp_path, chat_env(tmp_path))
    for _ in range(answers):
        question = chat.question()
        chat.teach(lambda q=question: oracle.answer(q).text)
    code, err = chat.finish()
    assert code == 0, err
    return chat.lines


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "content",
    [b"{not json", b"\xff\xfe garbage", b"", b'{"format": "something-else", "version": 1}', b"[]"],
)
def test_corrupt_kb_exits_2_and_is_never_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes
) -> None:
    kb = tmp_path / "kb.json"
    kb.write_bytes(content)
    before = kb.stat().st_mtime_ns
    _fails_with(capsys, ["chat", "--kb", str(kb)], f"knowledge file {kb}")
    assert kb.read_bytes() == content and kb.stat().st_mtime_ns == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kb.json"]


def test_unreadable_kb_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A directory cannot be read as a file, even by root (chmod 000 would not stop root).
    folder = tmp_path / "kb.json"
    folder.mkdir()
    _fails_with(capsys, ["chat", "--kb", str(folder)], "is a directory")
    _fails_with(capsys, ["chat", "--kb", str(tmp_path / "no" / "kb.json")], "does not exist")


def test_corrupt_kb_through_the_installed_script(tmp_path: Path) -> None:
    kb = tmp_path / "kb.json"
    kb.write_text('{"format": "curiobot-knowledge", "version": 1, "models": [{"feature": 3}]}')
    result = run_curiobot(["chat", "--kb", str(kb)], tmp_path, chat_env(tmp_path))
    assert result.returncode == 2
    assert result.stdout == ""
    assert re.fullmatch(r"curiobot: error: knowledge file .* is corrupt: .*\n", result.stderr)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["chat", "--scene", "missing.json"], "scene file not found: missing.json"),
        (["chat", "--image", "missing.png"], "image file not found"),
        (["chat", "--seed", "3"], "--seed needs --objects"),
        (["chat", "--objects", "0"], ""),
        (["chat", "--scene", "scene12", "--objects", "5"], "choose one of"),
        (["chat", "--oracle", "--image", "x.png"], "--oracle needs"),
        (["chat", "--max-level", "4"], "--max-level must be 1, 2 or 3"),
        (["chat", "--strategy", "nonsense"], "nonsense"),
        (["chat", "--log", "/nonexistent-dir/log.jsonl"], "does not exist"),
    ],
)
def test_bad_options_exit_2_with_one_line(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    _fails_with(capsys, argv, message)


def test_scene_files_that_are_not_scenes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("bad.json").write_text("{oops")
    _fails_with(capsys, ["chat", "--scene", "bad.json"], "not valid JSON")
    perceived = perceive(render(load_bundled("scene12")))
    save_scene(perceived, "perceived.json")
    _fails_with(capsys, ["chat", "--scene", "perceived.json"], "is a perceived scene")
    Path("not.png").write_bytes(b"plain text")
    _fails_with(capsys, ["chat", "--image", "not.png"], "not an image")
    write_png(np.full((50, 50, 3), 255, np.uint8), "white.png")
    _fails_with(capsys, ["chat", "--image", "white.png"], "no objects")


# --------------------------------------------------------------------------- other sources


def test_chat_on_a_generated_scene_a_scene_file_and_an_image(tmp_path: Path) -> None:
    env = chat_env(tmp_path)
    generated = run_curiobot(["chat", "--objects", "8", "--seed", "4"], tmp_path, env)
    assert generated.returncode == 0, generated.stderr
    assert said(generated.stdout)[1].startswith("What is the")
    # The same scene as a file without its seed, and as a picture: the robot sees the
    # same pixels and breaks ties with the same (default) seed, so asks the same.
    truth = dataclasses.replace(scene_for_seed(8, 4), seed=None)
    save_scene(truth, tmp_path / "scene.json")
    write_png(render(truth), tmp_path / "scene.png")
    from_file = run_curiobot(["chat", "--scene", "scene.json"], tmp_path, env)
    pictured = run_curiobot(["chat", "--image", "scene.png"], tmp_path, env)
    assert from_file.returncode == 0 and pictured.returncode == 0, pictured.stderr
    assert said(from_file.stdout)[1].startswith("What is the")
    assert said(pictured.stdout)[:2] == said(from_file.stdout)[:2]


def test_png_and_point_write_the_picture(tmp_path: Path) -> None:
    png = tmp_path / "out" / "scene.png"
    result = run_curiobot(
        ["chat", "--png", str(png), "--point"], tmp_path, chat_env(tmp_path), b"/known\n"
    )
    assert result.returncode == 0, result.stderr
    assert f"Scene image (the object asked about is circled): {png}" in result.stdout
    plain = render(load_bundled("scene12"))
    import cv2

    pointed = cv2.imread(str(png))
    assert pointed.shape == plain.shape and (pointed != plain).any()  # the ring is drawn
    assert (png.parent / "scene-known.png").exists()


# --------------------------------------------------------------------------- knowledge files


def test_missing_kb_is_created_at_the_first_save(tmp_path: Path) -> None:
    kb = tmp_path / "new.json"
    lines = _teach(tmp_path, "scene12", kb, answers=1)
    memory = Memory.from_json(json.loads(kb.read_text()))
    learned = next(s for s in lines if s.startswith("Learned: "))
    words = set(learned.removeprefix("Learned: ").split(".")[0].split())
    assert words and words <= {m.label for m in memory.models}


def test_resuming_in_a_new_scene_uses_what_was_learned(tmp_path: Path) -> None:
    kb = tmp_path / "kb.json"
    _teach(tmp_path, "scene12", kb, answers=4)
    memory = Memory.from_json(json.loads(kb.read_text()))
    learned = {m.label for m in memory.models} - {"white", "black"}
    # A different scene, and nothing known from --knows: only the file can teach it.
    fresh = run_curiobot(
        ["chat", "--scene", "scene30", "--knows", ""], tmp_path, chat_env(tmp_path)
    )
    resumed = run_curiobot(
        ["chat", "--scene", "scene30", "--knows", "", "--kb", str(kb)], tmp_path, chat_env(tmp_path)
    )
    assert fresh.returncode == 0 and resumed.returncode == 0
    assert said(fresh.stdout)[0].startswith("I don't know the name of anything in this scene")
    known = said(resumed.stdout)[0]
    assert known.startswith("In this scene I already know ")
    scene30 = load_bundled("scene30")
    here = {o.color for o in scene30.objects} | {o.shape for o in scene30.objects}
    # What it sees here first; what it knows from elsewhere said apart.
    in_scene, _, elsewhere = known.partition(" I also know ")
    for label in learned & here:
        assert label in in_scene
    assert not (learned - here) & set(re.findall(r"[a-z]+", in_scene))
    for label in learned - here:
        assert label in elsewhere


def test_sigint_while_waiting_for_a_piped_reply_saves_and_exits_130(tmp_path: Path) -> None:
    kb = tmp_path / "kb.json"
    oracle = Oracle(load_bundled("scene12"), np.random.default_rng(2))
    chat = PipedChat(["chat", "--kb", str(kb)], tmp_path, chat_env(tmp_path))
    first = chat.question()
    chat.teach(lambda: oracle.answer(first).text)
    chat.question()
    saved = json.loads(kb.read_text())
    chat.proc.send_signal(signal.SIGINT)
    # The signal alone must end it: closing its input now would race the signal
    # with an end of input (a normal end, exit 0) on a loaded machine.
    chat.proc.wait(timeout=60)
    code, err = chat.finish()
    assert code == 130 and "Traceback" not in err
    assert any(line.startswith("Done: 2 questions asked") for line in chat.lines)
    assert json.loads(kb.read_text()) == saved


def test_sigterm_ends_like_ctrl_c(tmp_path: Path) -> None:
    chat = PipedChat(["chat"], tmp_path, chat_env(tmp_path))
    chat.question()
    chat.proc.send_signal(signal.SIGTERM)
    chat.proc.wait(timeout=60)  # the signal alone, before the input ends (see above)
    code, err = chat.finish()
    assert code == 143 and err == ""
    assert chat.lines[-1].startswith("Done: 1 question asked")


def test_kb_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    kb = tmp_path / "kb.json"
    _teach(tmp_path, "scene12", kb, answers=2)
    assert main(["kb", "show", str(kb)]) == 0
    out = capsys.readouterr().out.splitlines()
    memory = Memory.from_json(json.loads(kb.read_text()))
    rows = rows_of(memory)
    assert out[0] == f"{kb}: {len(rows)} labels"
    assert [line.split("\t")[0] for line in out[1:]] == [r.label for r in rows]
    assert {r.label for r in rows} >= {"pink", "star", "green", "arrow"}
    assert any(line.startswith("pink\tcolor\t1\tLab ") for line in out)
    _fails_with(capsys, ["kb", "show", str(tmp_path / "none.json")], "not found")
    (tmp_path / "bad.json").write_text("[1, 2]")
    _fails_with(capsys, ["kb", "show", str(tmp_path / "bad.json")], "is corrupt")


def test_kb_file_is_written_atomically_and_keeps_its_mode(tmp_path: Path) -> None:
    kb = tmp_path / "kb.json"
    _teach(tmp_path, "scene12", kb, answers=1)
    os.chmod(kb, 0o600)
    _teach(tmp_path, "scene12", kb, answers=1)
    assert kb.stat().st_mode & 0o777 == 0o600
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
