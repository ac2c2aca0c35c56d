"""Helpers for the chat tests: drive the installed `curiobot chat` through pipes.

`PipedChat` runs the real console script as a subprocess with stdin and stdout
as pipes, and reads its output line by line on a thread, so that every wait
has a timeout and a broken chat fails a test instead of hanging it.
"""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import sys
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

#: Seconds any single wait for output may take (start-up loads spaCy and OpenCV).
TIMEOUT = 60.0
QUESTION = "What is the"


#: The robot's hints after a reply to a check it could not read: the check stands.
CHECK_HINTS = ("Please answer yes or no.", "Please tell me which one: ")


def is_check(line: str) -> bool:
    """Whether a robot line is a check it asks before it learns ("You don't sound sure:
    is it a brown moon?", "Do you mean a parallelogram or a square?"), a question that
    is not one of its "What is the ...?" questions, or its hint that the check stands."""
    return (line.endswith("?") and not line.startswith(QUESTION)) or line.startswith(CHECK_HINTS)


def curiobot() -> list[str]:
    """The installed console script (the one CI installs), else `python -m`."""
    script = Path(sys.executable).with_name("curiobot")
    if script.exists():
        return [str(script)]
    found = shutil.which("curiobot")
    return [found] if found else [sys.executable, "-m", "curiobot.chat"]


def chat_env(state: Path, **extra: str) -> dict[str, str]:
    """An environment that keeps history out of $HOME, temp files in the test's
    folder (the parent of `state`), and asks for no colors."""
    env = dict(os.environ)
    env.update(
        CURIOBOT_STATE_DIR=str(state), TMPDIR=str(state.parent), PYTHONUNBUFFERED="1", **extra
    )
    env.pop("COLORTERM", None)
    return env


def said(stdout: str) -> list[str]:
    """A piped chat's lines after the first, which names the scene's picture file
    ("Scene image: PATH", a fresh temporary path in every run)."""
    lines = stdout.splitlines()
    assert lines and lines[0].startswith("Scene image: "), lines[:2]
    return lines[1:]


@dataclass
class PipedChat:
    """A `curiobot` process with piped stdin/stdout; output is collected line by line."""

    args: Sequence[str]
    cwd: Path
    env: dict[str, str]
    lines: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.proc = subprocess.Popen(
            [*curiobot(), *self.args],
            cwd=self.cwd,
            env=self.env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        self._queue: queue.Queue[str | None] = queue.Queue()
        self._ended = False
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for raw in self.proc.stdout:
            self._queue.put(raw.decode("utf-8", errors="replace").rstrip("\n"))
        self._queue.put(None)

    def next_line(self, timeout: float = TIMEOUT) -> str | None:
        """The next output line, or None at end of output."""
        if self._ended:
            return None
        try:
            line = self._queue.get(timeout=timeout)
        except queue.Empty:
            self.kill()
            raise AssertionError(
                f"no output for {timeout} s; last lines: {self.lines[-5:]}"
            ) from None
        if line is None:
            self._ended = True
        else:
            self.lines.append(line)
        return line

    def until(self, predicate: Callable[[str], bool], timeout: float = TIMEOUT) -> str:
        """Read lines until one satisfies `predicate`; that line."""
        while True:
            line = self.next_line(timeout)
            if line is None:
                raise AssertionError(f"output ended first; last lines: {self.lines[-8:]}")
            if predicate(line):
                return line

    def question(self, timeout: float = TIMEOUT) -> str:
        return self.until(lambda s: s.startswith(QUESTION), timeout)

    def teach(self, reply: Callable[[], str], timeout: float = TIMEOUT) -> str:
        """Send `reply()` and read until the robot says what it learned; a check it asks
        first (a hedge to confirm) gets `reply()` again, as a person repeats an answer.
        The "Learned: " line."""
        self.send(reply())
        while True:
            line = self.until(lambda s: s.startswith("Learned: ") or is_check(s), timeout)
            if line.startswith("Learned: "):
                return line
            self.send(reply())

    def send(self, text: str | bytes) -> None:
        assert self.proc.stdin is not None
        data = text if isinstance(text, bytes) else text.encode("utf-8")
        self.proc.stdin.write(data + b"\n")
        self.proc.stdin.flush()

    def close_input(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()

    def rest(self, timeout: float = TIMEOUT) -> list[str]:
        """Every line until the end of output."""
        out = []
        while (line := self.next_line(timeout)) is not None:
            out.append(line)
        return out

    def finish(self, timeout: float = TIMEOUT) -> tuple[int, str]:
        """Wait for exit; (exit code, stderr)."""
        if self.proc.stdin is not None and not self.proc.stdin.closed:
            self.close_input()
        self.rest(timeout)
        code = self.proc.wait(timeout=timeout)
        assert self.proc.stderr is not None
        return code, self.proc.stderr.read().decode("utf-8", errors="replace")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)


def run_curiobot(
    args: Sequence[str], cwd: Path, env: dict[str, str], stdin: bytes = b""
) -> subprocess.CompletedProcess[str]:
    """Run `curiobot ARGS` to the end with the given stdin."""
    proc = subprocess.run(
        [*curiobot(), *args],
        cwd=cwd,
        env=env,
        input=stdin,
        capture_output=True,
        timeout=TIMEOUT * 2,
    )
    return subprocess.CompletedProcess(
        proc.args,
        proc.returncode,
        proc.stdout.decode("utf-8", errors="replace"),
        proc.stderr.decode("utf-8", errors="replace"),
    )
