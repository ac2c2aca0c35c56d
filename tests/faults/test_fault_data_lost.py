"""Data that was lost or corrupted (issue 24), each reproduction as a test.

- A knowledge file of older versions (ten-number shape descriptors) keeps its
  models and learns new shapes: the file then holds both lengths, and loads.
- An outside program writes a 401-digit integer (or 1e308) into the --kb file
  mid-session: the next save fails, says so, and never says "saved"; the end
  keeps everything in a recovery file; the file stays as they wrote it.
- `curiobot report s1 --out s1` on a shard leaves it a shard, which merges.
- `--record notes.txt` never overwrites an unrelated notes.kb.json.
- A transcript the disk refuses is kept in the state folder, and said.
- A dangling --kb symlink makes no folders.
(The temp files of a killed save: test_fault_saving.py; signals during a
save: test_fault_signals.py; /save onto other outputs: test_fault_outputs.py.)
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path
from typing import Any

import pytest
from _reliability_support import ChatRun, kb_words, learned_words, oracle_for, run_chat

from curiobot.chat.cli import main

SCENE = ["--objects", "8", "--seed", "3", "--knows", ""]


def _chat(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    *,
    seed: int = 3,
    **kw: Any,
) -> ChatRun:
    monkeypatch.chdir(tmp_path)
    scene = ["--objects", "8", "--seed", str(seed), "--knows", ""]
    return run_chat(["chat", *scene, *argv], capsys, monkeypatch, oracle=oracle_for(8, seed), **kw)


def _unsaved(stem: str) -> list[Path]:
    return sorted((Path(os.environ["CURIOBOT_STATE_DIR"]) / "unsaved").glob(f"{stem}-*"))


# --------------------------------------------------------------------------- old descriptors


def test_a_file_of_old_shape_descriptors_learns_new_shapes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.core.memory import Memory, Model
    from curiobot.scenes.perception import canonical_shape_descriptor

    kb = tmp_path / "old.json"
    star = canonical_shape_descriptor("star")[:10]  # as curiobot 0.1 wrote them
    kb.write_text(json.dumps(Memory((Model("shape", "star", star),)).to_json()))
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=8)
    assert run.code == 0 and "Could not save" not in "\n".join(run.lines), run.lines
    doc = json.loads(kb.read_text())
    lengths = {len(m["value"]) for m in doc["models"] if m["feature"] == "shape"}
    assert lengths == {10, 24}  # the old model kept as it was, new shapes at today's length
    assert learned_words(run.lines) | {"star"} <= kb_words(kb)
    again = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], seed=5, answers=3)
    assert again.code == 0 and learned_words(run.lines) <= kb_words(kb)


# --------------------------------------------------------------------------- hostile numbers


@pytest.mark.parametrize("number", ["9" * 401, "1e308"])
def test_a_huge_number_written_into_the_kb_mid_session(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    number: str,
) -> None:
    kb = tmp_path / "kb.json"
    written: list[bytes] = []

    def outside_program() -> None:
        doc = json.loads(kb.read_text())
        doc["models"].append({"feature": "color", "label": "weird", "value": [0.5, 1, 2]})
        written.append(json.dumps(doc).replace("[0.5, 1, 2]", f"[{number}, 1, 2]").encode())
        kb.write_bytes(written[0])

    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=4,
                actions={2: outside_program})  # fmt: skip
    assert "Traceback" not in run.err
    after = run.lines[next(i for i, s in enumerate(run.lines) if s.startswith("Could not save")) :]
    assert not any(s.startswith(("Saved", "What I know is saved")) for s in after)
    assert run.code == 1 and run.err.startswith(f"curiobot: error: NOT SAVED to {kb}: ")
    assert kb.read_bytes() == written[0]  # their file, left as they wrote it
    (copy,) = _unsaved("kb")
    assert learned_words(run.lines) <= kb_words(copy)


# --------------------------------------------------------------------------- shards


def _batch(out: Path, *extra: str) -> None:
    argv = ["batch", "--scenes", "3", "--objects", "5", "--strategies", "proposed", "--out",
            str(out), "--quiet", "--no-plots", *extra]  # fmt: skip
    assert main(argv) == 0


def test_a_shard_re_rendered_in_place_stays_a_shard_that_merges(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shards = [tmp_path / f"s{i}" for i in (1, 2, 3)]
    for i, folder in enumerate(shards, 1):
        _batch(folder, "--shard", f"{i}/3")
    before = (shards[0] / "results.json").read_bytes()
    assert main(["report", str(shards[0]), "--out", str(shards[0]), "--quiet", "--no-plots"]) == 0
    assert (shards[0] / "results.json").read_bytes() == before
    # Two merged, then merged with the third: the one results.json a single run writes.
    part = tmp_path / "s12"
    assert main(["report", str(shards[0]), str(shards[1]), "--out", str(part), "--quiet"]) == 0
    assert json.loads((part / "results.json").read_text())["settings"]["shards"] == [
        {"index": 1, "count": 3},
        {"index": 2, "count": 3},
    ]
    merged = tmp_path / "all"
    assert main(["report", str(part), str(shards[2]), "--out", str(merged), "--quiet"]) == 0
    _batch(tmp_path / "whole")
    assert (merged / "results.json").read_bytes() == (tmp_path / "whole/results.json").read_bytes()
    capsys.readouterr()


# --------------------------------------------------------------------------- --record


def test_record_never_overwrites_an_unrelated_knowledge_copy(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    kb = tmp_path / "kb.json"
    first = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb)], answers=2)
    assert first.code == 0
    notes = tmp_path / "notes.kb.json"
    notes.write_text('{"my": "notes"}')
    code = main(["chat", *SCENE, "--kb", str(kb), "--record", "notes.txt"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "--record notes.txt would overwrite notes.kb.json" in err
    assert notes.read_text() == '{"my": "notes"}' and not Path("notes.txt").exists()
    # The copy of an earlier recording to the same name is replaced, as it is ours.
    notes.unlink()
    for _ in range(2):
        run = _chat(tmp_path, capsys, monkeypatch, ["--kb", str(kb), "--record", "notes.txt"],
                    answers=1)  # fmt: skip
        assert run.code == 0, run.err
        assert "kb-start: notes.kb.json" in Path("notes.txt").read_text()


def test_a_transcript_the_disk_refuses_is_kept_and_said(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.chat import safeio

    real = safeio.atomic_write_bytes
    record = tmp_path / "r.txt"

    def full_disk(path: Path, data: bytes) -> Path:
        if Path(path).name == record.name:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, data)

    monkeypatch.setattr(safeio, "atomic_write_bytes", full_disk)
    run = _chat(tmp_path, capsys, monkeypatch, ["--record", str(record)], answers=3)
    assert run.code == 1 and "Traceback" not in run.err
    assert run.err.startswith(f"curiobot: error: NOT SAVED: the transcript {record} ")
    (kept,) = _unsaved("r")
    assert kept.read_text().startswith("# Recorded by curiobot chat --record")
    assert any(str(kept) in s for s in run.lines) and not record.exists()


# --------------------------------------------------------------------------- links


def test_a_dangling_kb_symlink_makes_no_folders(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("kb.json").symlink_to(tmp_path / "deep" / "er" / "kb.json")
    assert main(["chat", *SCENE, "--kb", "kb.json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a symbolic link to" in err and "does not exist" in err
    assert not (tmp_path / "deep").exists()
    # A link into a folder that exists is written through, as before.
    (tmp_path / "deep").mkdir()
    Path("k2.json").symlink_to(tmp_path / "deep" / "kb.json")
    run = _chat(tmp_path, capsys, monkeypatch, ["--kb", "k2.json"], answers=2)
    assert run.code == 0 and learned_words(run.lines) <= kb_words(tmp_path / "deep" / "kb.json")
