"""Outputs that would overwrite inputs, and output paths that cannot be written.

Every case must exit 2 with one line before anything is written: the input
keeps its bytes (and its time stamp), and no other file appears.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from curiobot.chat.cli import main
from curiobot.scenes.bundled import load_bundled
from curiobot.scenes.model import save_scene
from curiobot.scenes.render import render, write_png

KB = {"format": "curiobot-knowledge", "version": 1, "models": [], "objects": []}


def _files(folder: Path) -> dict[str, tuple[bytes, int]]:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.iterdir()}


def _refused(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("curiobot: error: "), err
    assert message in err, err
    return err


@pytest.mark.parametrize(
    ("argv", "victim", "message"),
    [
        (["chat", "--kb", "F", "--record", "F"], "F", "--record F is the same file as --kb F"),
        (["chat", "--kb", "F", "--png", "F"], "F", "--png F is the same file as --kb F"),
        (["chat", "--scene", "S.json", "--png", "S.json"], "S.json",
         "--png S.json is the same file as --scene S.json"),
        (["scene", "perceive", "i.png", "--out", "i.png"], "i.png",
         "--out i.png is the same file as IMAGE i.png"),
        (["chat", "--kb", "F", "--log", "F"], "F", "--log F is the same file as --kb F"),
        (["chat", "--log", "L", "--record", "L"], None, "--record L is the same file as --log L"),
        (["scene", "new", "--objects", "5", "--seed", "1", "--out", "n.json", "--png", "n.json"],
         None, "--png n.json is the same file as --out n.json"),
        (["scene", "show", "S.json", "--png", "S.json"], "S.json",
         "--png S.json is the same file as SCENE S.json"),
        (["chat", "--png", "p.png", "--record", "p-known.png"], None,
         "--record p-known.png is the same file as --png (labeled copy) p-known.png"),
    ],
)  # fmt: skip
def test_an_output_that_is_an_input_is_refused(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    victim: str | None,
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("F").write_text(json.dumps(KB))
    save_scene(load_bundled("scene12"), "S.json")
    write_png(render(load_bundled("scene12")), "i.png")
    before = _files(tmp_path)
    _refused(capsys, argv, message)
    assert _files(tmp_path) == before  # nothing written, nothing touched
    if victim is not None:
        assert victim in before


def test_the_same_file_by_another_name_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A symlink or a hard link to the knowledge file is still the knowledge file."""
    monkeypatch.chdir(tmp_path)
    Path("kb.json").write_text(json.dumps(KB))
    Path("link.json").symlink_to("kb.json")
    Path("hard.json").hardlink_to("kb.json")
    _refused(capsys, ["chat", "--kb", "kb.json", "--log", "link.json"], "is the same file as")
    _refused(capsys, ["chat", "--kb", "kb.json", "--png", "hard.json"], "is the same file as")
    assert json.loads(Path("kb.json").read_text()) == KB


def test_record_beside_its_own_knowledge_copy_is_refused_not_a_same_file_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """--record t.txt copies the --kb file to t.kb.json: with --kb t.kb.json, onto itself."""
    monkeypatch.chdir(tmp_path)
    Path("t.kb.json").write_text(json.dumps(KB))
    before = _files(tmp_path)
    _refused(
        capsys,
        ["chat", "--kb", "t.kb.json", "--record", "t.txt"],
        "--record (knowledge copy) t.kb.json is the same file as --kb t.kb.json",
    )
    assert _files(tmp_path) == before


def test_a_png_whose_folder_cannot_be_made(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("plain-file").write_text("x")
    _refused(
        capsys,
        ["chat", "--png", "plain-file/pictures/scene.png"],
        "cannot make the folder for picture plain-file/pictures/scene.png: "
        "plain-file is not a folder",
    )
    from _reliability_support import read_only

    Path("locked").mkdir()
    with read_only(Path("locked")):
        assert main(["chat", "--png", "locked/sub/scene.png"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "locked" in err and "Traceback" not in err
    assert not any(Path("locked").iterdir())
