"""Fuzzing every JSON reader with hostile JSON: 0 tracebacks, 0 hangs.

Each reader (scene, knowledge, transcript, results, runs, provenance, study
logs) gets a valid document of its format with one value replaced by
something hostile: an integer of 40 to 700 digits, NaN, Infinity, 1e999,
nesting thousands deep, or any JSON value of the wrong type. It must either
read the document (and then what reads it next must work too: the report's
statistics, the study's export and report, the knowledge base) or refuse it
with its own one-line error, which the CLI turns into exit 2. Any other
exception is a traceback, and fails the test.

Every reader also gets a FIFO and /dev/zero in place of its file, and must
refuse them unread. A SIGALRM guard turns a reader that blocks into a
failure instead of a hung suite (the bound, not a speed test).
"""

from __future__ import annotations

import json
import os
import signal
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from _hostile_data import (
    kb_doc,
    log_rows,
    provenance_doc,
    results_doc,
    runs_lines,
    with_raw,
    write_log,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curiobot.chat.errors import UsageError
from curiobot.chat.transcript import TranscriptError
from curiobot.core.errors import KnowledgeError
from curiobot.scenes.model import SceneError

FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
#: The errors a reader may raise: each is one line and exit 2 at the CLI.
REFUSALS = (UsageError, SceneError, KnowledgeError, TranscriptError)
#: Seconds a whole fuzz test may take before it counts as hung.
HANG_BOUND = 120

json_leaf = (
    st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.floats() | st.text(max_size=8)
)
json_value = st.recursive(
    json_leaf,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                max_size=3),
    max_leaves=8,
)  # fmt: skip

#: JSON texts (some not strictly JSON: NaN, Infinity) that no reader should choke on.
hostile = st.one_of(
    st.integers(10**40, 10**700).map(str),
    st.integers(-(10**700), -(10**40)).map(str),
    st.sampled_from(["NaN", "Infinity", "-Infinity", "1e999", "-1e999", "1e-999", "-1", "0"]),
    st.integers(65, 3000).map(lambda d: "[" * d + "]" * d),
    st.integers(65, 300).map(lambda d: '{"a":' * d + "0" + "}" * d),
    json_value.map(lambda v: json.dumps(v, allow_nan=True)),
    st.text(max_size=20).map(json.dumps),
)


def _paths(doc: Any) -> list[tuple[str | int, ...]]:
    """Every key path in a document, the root () first."""
    out: list[tuple[str | int, ...]] = []

    def walk(value: Any, path: tuple[str | int, ...]) -> None:
        out.append(path)
        if isinstance(value, dict):
            for key, item in value.items():
                walk(item, (*path, key))
        elif isinstance(value, list):
            for i, item in enumerate(value):
                walk(item, (*path, i))

    walk(doc, ())
    return out


def _broken(data: st.DataObject, doc: Any) -> str:
    """`doc` as JSON text with the value at one of its paths (or a new key) made hostile."""
    raw = data.draw(hostile, label="hostile value")
    path = data.draw(st.sampled_from(_paths(doc)), label="at")
    if not path:
        return raw
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    if isinstance(parent, dict) and data.draw(st.booleans(), label="a new key beside it"):
        path = (*path[:-1], "extra")
    return with_raw(doc, list(path), raw)


@pytest.fixture
def scratch() -> Iterator[Path]:
    """A folder for the example being run (hypothesis reuses one test's fixtures)."""
    with tempfile.TemporaryDirectory(prefix="curiobot-fuzz-") as folder:
        yield Path(folder)


@pytest.fixture(autouse=True)
def _hang_bound() -> Iterator[None]:
    def hung(signum: int, frame: object) -> None:
        raise TimeoutError(f"a reader ran {HANG_BOUND} s: hung")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(HANG_BOUND)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _refused_or_read(read: Callable[[], object]) -> bool:
    """Run a reader: True if it read, False if it refused in one line; anything else fails."""
    try:
        read()
    except REFUSALS as exc:
        assert "\n" not in str(exc).strip(), exc
        return False
    return True


def _fresh(folder: Path, name: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    for p in path.parent.iterdir():
        if p.is_file():
            p.unlink()
    return path


# --------------------------------------------------------------------------- the readers


def _scene_doc() -> dict[str, Any]:
    from curiobot.scenes.bundled import load_bundled

    return load_bundled("scene12").to_json()


def read_scene(path: Path) -> None:
    from curiobot.scenes.model import load_scene

    load_scene(path)


def read_knowledge(path: Path) -> None:
    from curiobot.chat.persistence import read_knowledge_file

    memory = read_knowledge_file(path)
    assert memory is not None
    assert all(isinstance(v, float) for m in memory.models for v in m.value)


def read_results_folder(folder: Path) -> None:
    from curiobot.chat.batch.report import summary_markdown
    from curiobot.chat.batch.store import merge_folders

    merged = merge_folders([folder])
    summary_markdown(merged.runs, merged.strategies)  # what the report computes next


def read_runs(path: Path) -> None:
    from curiobot.chat.batch.store import read_runs_file

    found = read_runs_file(path, ["proposed", "random"])
    for session in found.sessions:
        session.to_json()


def read_provenance_folder(folder: Path) -> None:
    from curiobot.chat.batch.provenance import markdown, read_provenance

    doc = read_provenance(folder)
    assert doc is not None
    markdown(doc)


def read_study_folder(folder: Path) -> None:
    from curiobot.chat.study.export import write_export
    from curiobot.chat.study.report import build_report
    from curiobot.chat.study.sessions import read_study

    study = read_study(folder)
    out = folder.parent / "export" / "study.csv"
    out.parent.mkdir(exist_ok=True)
    write_export(study, out)
    build_report(study)


def read_transcript(path: Path) -> None:
    from curiobot.chat.transcript import parse_transcript

    parse_transcript(path)


# --------------------------------------------------------------------------- fuzzing


@FUZZ
@given(st.data())
def test_scene_reader_on_hostile_json(scratch: Path, data: st.DataObject) -> None:
    path = _fresh(scratch, "scene.json")
    path.write_text(_broken(data, _scene_doc()))
    _refused_or_read(lambda: read_scene(path))


@FUZZ
@given(st.data())
def test_knowledge_reader_on_hostile_json(scratch: Path, data: st.DataObject) -> None:
    path = _fresh(scratch, "kb.json")
    path.write_text(_broken(data, kb_doc()))
    _refused_or_read(lambda: read_knowledge(path))


@FUZZ
@given(st.data())
def test_results_reader_on_hostile_json(scratch: Path, data: st.DataObject) -> None:
    path = _fresh(scratch / "in", "results.json")
    path.write_text(_broken(data, results_doc()))
    _refused_or_read(lambda: read_results_folder(path.parent))


@FUZZ
@given(st.data(), st.integers(0, 3))
def test_runs_reader_on_hostile_json(scratch: Path, data: st.DataObject, line: int) -> None:
    docs = runs_lines()
    lines = [json.dumps(d) for d in docs]
    lines[line] = _broken(data, docs[line])
    path = _fresh(scratch, "runs.jsonl")
    path.write_text("".join(f"{t}\n" for t in lines))
    _refused_or_read(lambda: read_runs(path))


@FUZZ
@given(st.data())
def test_provenance_reader_on_hostile_json(scratch: Path, data: st.DataObject) -> None:
    path = _fresh(scratch / "in", "provenance.json")
    path.write_text(_broken(data, provenance_doc()))
    _refused_or_read(lambda: read_provenance_folder(path.parent))


@FUZZ
@given(st.data(), st.integers(0, 2))
def test_study_log_reader_on_hostile_json(scratch: Path, data: st.DataObject, row: int) -> None:
    rows: list[Any] = log_rows() + log_rows("B")
    rows[row] = _broken(data, rows[row])
    path = write_log(_fresh(scratch / "logs", "s.jsonl"), rows)
    _refused_or_read(lambda: read_study_folder(path.parent))


transcript_line = st.one_of(
    st.builds("robot / {}".format, st.sampled_from(
        ["(?:(?:a{1000}){1000}){1000}", "a{99999999999}", "(a{500}){500}", "[" * 3000, "\\",
         "(?:x{30}){30}", "^What is the"])),
    st.builds("{}: {}".format, st.sampled_from(["seed", "max-level", "kb", "kb-start", "knows"]),
              hostile),
    st.builds("restart: {}".format, st.builds("seed={}".format, hostile)),
    st.builds("expect {}".format, st.builds("knowledge {}".format, hostile)),
    st.builds("expect asked {}".format, hostile),
    st.builds("human: {}".format, hostile),
)  # fmt: skip


@FUZZ
@given(st.lists(transcript_line, max_size=8))
def test_transcript_reader_on_hostile_lines(scratch: Path, lines: list[str]) -> None:
    path = _fresh(scratch, "t.txt")
    path.write_text("scene: scene12\n\n" + "\n".join(["human: /quit", *lines]) + "\n")
    _refused_or_read(lambda: read_transcript(path))


@settings(FUZZ, max_examples=8)
@given(st.data(), st.sampled_from(["scene", "kb-start"]))
def test_replay_on_transcripts_with_hostile_json_files(
    scratch: Path, data: st.DataObject, which: str
) -> None:
    from curiobot.chat.replay import replay_file

    folder = scratch / "t"
    _fresh(folder, "t.txt")
    if which == "scene":
        (folder / "input.json").write_text(_broken(data, _scene_doc()))
        header = f"scene: {folder / 'input.json'}\n"
    else:
        (folder / "input.json").write_text(_broken(data, kb_doc()))
        header = "scene: scene12\nkb-start: input.json\n"
    (folder / "t.txt").write_text(header + "\nhuman: /quit\n")
    _refused_or_read(lambda: replay_file(folder / "t.txt"))


# --------------------------------------------------------------------------- not regular files

READERS: dict[str, tuple[str, Callable[[Path], object]]] = {
    "scene": ("scene.json", read_scene),
    "knowledge": ("kb.json", read_knowledge),
    "transcript": ("t.txt", read_transcript),
    "results": ("in/results.json", lambda p: read_results_folder(p.parent)),
    "runs": ("runs.jsonl", read_runs),
    "provenance": ("in/provenance.json", lambda p: read_provenance_folder(p.parent)),
    "study log": ("logs/s.jsonl", lambda p: read_study_folder(p.parent)),
}


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
@pytest.mark.parametrize("reader", READERS)
def test_every_reader_refuses_fifos_and_dev_zero(tmp_path: Path, reader: str, kind: str) -> None:
    name, read = READERS[reader]
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    if reader == "study log":
        write_log(path.with_name("real.jsonl"), log_rows())  # a session, and the odd file
    if kind == "fifo":
        os.mkfifo(path)
    else:
        path.symlink_to("/dev/zero")
    if reader == "study log":
        # A folder's *.jsonl that are not regular files are not logs: skipped, never read.
        read(path)
        return
    with pytest.raises(REFUSALS, match="not a regular file"):
        read(path)


def test_a_valid_document_of_every_format_is_read(tmp_path: Path) -> None:
    """The templates the fuzzing breaks are valid, so a refusal is the break's doing."""
    (tmp_path / "scene.json").write_text(json.dumps(_scene_doc()))
    (tmp_path / "kb.json").write_text(json.dumps(kb_doc()))
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "results.json").write_text(json.dumps(results_doc()))
    (tmp_path / "in" / "provenance.json").write_text(json.dumps(provenance_doc()))
    (tmp_path / "runs.jsonl").write_text("".join(json.dumps(d) + "\n" for d in runs_lines()))
    write_log(tmp_path / "logs" / "s.jsonl", log_rows() + log_rows("B"))
    (tmp_path / "t.txt").write_text("scene: scene12\n\nrobot / ^What is the\nhuman: /quit\n")
    for name, read in READERS.values():
        assert _refused_or_read(lambda: read(tmp_path / name)), name  # noqa: B023
