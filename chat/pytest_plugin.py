"""A pytest plugin that collects curiobot transcripts as tests, for any project.

Installed with curiobot (entry point `pytest11`), it does nothing until told
which files are transcripts, so that it never collects another project's
text files by surprise:

    # pytest.ini, or [tool.pytest.ini_options] in pyproject.toml
    curiobot_transcripts = transcripts/*.txt

or `pytest --curiobot-transcripts 'transcripts/*.txt'`. A pattern with a "/"
is matched against the path from the root folder (rootdir); one without, against
the file name, as pytest's own `python_files`. Each transcript is one test item,
named after its file, replayed exactly as `curiobot replay` does; a mismatch
shows the expected and actual lines, a malformed transcript its one-line error.
`-p no:curiobot` turns the plugin off.
"""

from __future__ import annotations

from collections.abc import Iterator
from fnmatch import fnmatch
from pathlib import Path
from typing import Any

import pytest

INI = "curiobot_transcripts"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addini(INI, type="args", default=[],
                  help="glob patterns of curiobot transcripts to collect as tests")  # fmt: skip
    group = parser.getgroup("curiobot")
    group.addoption(
        "--curiobot-transcripts", action="append", default=[], metavar="GLOB",
        help="collect the files matching GLOB as curiobot transcripts (may be repeated)",
    )  # fmt: skip


def _patterns(config: pytest.Config) -> list[str]:
    return [*config.getini(INI), *config.getoption("curiobot_transcripts")]


def matches(pattern: str, path: Path, root: Path) -> bool:
    """A path pattern (with "/") against the path from the root; a bare one against the name."""
    if "/" not in pattern:
        return fnmatch(path.name, pattern)
    try:
        shown = path.relative_to(root).as_posix()
    except ValueError:
        shown = path.as_posix()
    return fnmatch(shown, pattern) or fnmatch(path.as_posix(), pattern)


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    config = parent.config
    patterns = _patterns(config)
    if patterns and any(matches(p, file_path, config.rootpath) for p in patterns):
        return TranscriptFile.from_parent(parent, path=file_path)
    return None


class TranscriptFile(pytest.File):
    """One transcript file, holding one test item."""

    def collect(self) -> Iterator[pytest.Item]:
        yield TranscriptItem.from_parent(self, name=self.path.stem)


class TranscriptMismatch(Exception):
    """The replay said other lines than the transcript expects (the report is the message)."""


class TranscriptItem(pytest.Item):
    """Replays its transcript; fails with the report of what differed."""

    def runtest(self) -> None:
        from curiobot.chat.replay import replay_file

        result = replay_file(self.path)
        if not result.ok:
            raise TranscriptMismatch(result.report)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> Any:
        from curiobot.chat.errors import UsageError
        from curiobot.chat.transcript import TranscriptError

        if isinstance(excinfo.value, TranscriptMismatch):
            return str(excinfo.value)
        if isinstance(excinfo.value, TranscriptError | UsageError):
            return f"malformed transcript: {excinfo.value}"
        return super().repr_failure(excinfo, style=style)

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, f"curiobot transcript {self.name}"
