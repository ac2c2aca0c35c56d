"""Shared test setup: transcript collection and the hypothesis profile.

Every `tests/transcripts/*.txt` is a test item of its own, named after its
file, and runs through `curiobot.chat.replay` exactly as `curiobot replay` does.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_configure(config: pytest.Config) -> None:
    """Let the programs the tests start receive Ctrl-C, as they would from a terminal.

    A shell without job control starts background commands with SIGINT
    ignored (nohup and `cmd &` in a script do), and an ignored signal stays
    ignored in every child: the tests that interrupt a chat or a batch would
    then see it carry on. A handled signal is reset to the default in a child.
    """
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def _isolated_state(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch):
    """Keep chat history and other per-user state out of the user's home."""
    state = tmp_path_factory.mktemp("state")
    monkeypatch.setenv("CURIOBOT_STATE_DIR", str(state))
    yield


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.suffix == ".txt" and file_path.parent.name == "transcripts":
        return TranscriptFile.from_parent(parent, path=file_path)
    return None


class TranscriptFile(pytest.File):
    def collect(self) -> Iterator[pytest.Item]:
        yield TranscriptItem.from_parent(self, name=self.path.stem)


class TranscriptFailure(Exception):
    pass


class TranscriptItem(pytest.Item):
    def runtest(self) -> None:
        from curiobot.chat.replay import replay_file

        result = replay_file(self.path)
        if not result.ok:
            raise TranscriptFailure(result.report)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style=None) -> str:
        if isinstance(excinfo.value, TranscriptFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, f"transcript {self.name}"
