"""`curiobot replay --junit-xml`, and the pytest plugin other projects collect transcripts with."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from importlib.metadata import entry_points
from pathlib import Path

import pytest

from curiobot.chat.cli import main

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "transcripts" / "dont_know.txt"


def _failing(folder: Path) -> Path:
    """dont_know.txt with one robot line changed: a mismatch at that line."""
    text = GOOD.read_text().replace("No problem, let's look", "No problem, let us look", 1)
    path = folder / "wrong.txt"
    path.write_text(text)
    return path


def _malformed(folder: Path) -> Path:
    path = folder / "broken.txt"
    path.write_text("scene: scene12\nsemantics: paper\nthis line means nothing\n")
    return path


def test_junit_xml_has_one_case_per_transcript(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    report = tmp_path / "reports" / "replay.xml"  # its folder is made
    files = [GOOD, _failing(tmp_path), _malformed(tmp_path)]
    code = main(["replay", *map(str, files), "--junit-xml", str(report)])
    assert code == 2  # a malformed file wins over a mismatch, as without --junit-xml
    out = capsys.readouterr().out
    assert "1 passed, 1 failed, 1 malformed" in out
    suite = ET.parse(report).getroot().find("testsuite")
    assert suite is not None
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("3", "1", "1")
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert set(cases) == {"dont_know", "wrong", "broken"}
    assert cases["dont_know"].find("failure") is None and cases["dont_know"].find("error") is None
    failure = cases["wrong"].find("failure")
    assert failure is not None and "let's look" in (failure.text or "")
    assert "let us look" in (failure.text or "")  # expected and actual lines, as printed
    error = cases["broken"].find("error")
    assert error is not None and "broken.txt" in (error.get("message") or "")
    assert all(float(c.get("time") or -1) >= 0 for c in cases.values())


def test_junit_xml_never_overwrites_a_transcript(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    copy = tmp_path / "t.txt"
    copy.write_text(GOOD.read_text())
    assert main(["replay", str(copy), "--junit-xml", str(copy)]) == 2
    assert "same file" in capsys.readouterr().err
    assert copy.read_text() == GOOD.read_text()


def test_the_plugin_is_registered_for_pytest() -> None:
    found = [e for e in entry_points(group="pytest11") if e.name == "curiobot"]
    assert [e.value for e in found] == ["curiobot.chat.pytest_plugin"]


def _pytest(project: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_DISABLE_PLUGIN_AUTOLOAD"}
    env["PYTEST_ADDOPTS"] = ""
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
        cwd=project, capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip


def test_another_project_collects_its_transcripts(tmp_path: Path) -> None:
    """Loaded by its entry point alone; inert until told which files are transcripts."""
    project = tmp_path / "project"
    (project / "talks").mkdir(parents=True)
    (project / "talks" / "good.txt").write_text(GOOD.read_text())
    _failing(project / "talks")
    (project / "notes.txt").write_text("not a transcript\n")
    (project / "pytest.ini").write_text("[pytest]\n")
    idle = _pytest(project)
    assert "no tests ran" in idle.stdout, idle.stdout + idle.stderr

    (project / "pytest.ini").write_text("[pytest]\ncuriobot_transcripts = talks/*.txt\n")
    done = _pytest(project, "-rA")
    assert "1 failed, 1 passed" in done.stdout, done.stdout + done.stderr
    assert "PASSED talks/good.txt::good" in done.stdout
    assert "let us look" in done.stdout  # the mismatch report, not a traceback
    assert "Traceback" not in done.stdout

    (project / "pytest.ini").write_text("[pytest]\n")
    by_option = _pytest(project, "--curiobot-transcripts", "good.txt")
    assert "1 passed" in by_option.stdout and "failed" not in by_option.stdout, by_option.stdout
