"""Helpers of the fault suite: chats run in-process with a scripted human, and a warm spawner.

`run_chat` runs `curiobot chat` through `cli.main` (what the console script
calls) with stdin and stdout replaced: the human answers every question with
the simulated human's (the oracle's) reply, and `actions` run just before a
given answer, so that a fault (a read-only folder, a file changed by someone
else, a closed stdout) strikes at a known moment of a real session.

`Zygote` (see _zygote.py) starts real `curiobot` processes in milliseconds,
for the tests that kill or interrupt them dozens of times.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import queue
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pytest

if TYPE_CHECKING:
    from curiobot.chat.sim.oracle import Oracle

HERE = Path(__file__).resolve().parent
QUESTION = "What is the"
#: The robot's hints after a reply to one of its checks that it could not read.
CHECK_HINTS = ("Please answer yes or no.", "Please tell me which one: ")


def is_check(line: str) -> bool:
    """Whether a line is a check the robot asks before it learns ("You don't sound sure:
    is it a red circle?"), or its hint that the check stands: answered with the answer
    again, as a person repeats what they see."""
    return (line.endswith("?") and not line.startswith(QUESTION)) or line.startswith(CHECK_HINTS)


def oracle_for(objects: int | None = None, seed: int = 0, bundled: str | None = None) -> Oracle:
    """The simulated human of a generated (or bundled) scene."""
    from curiobot.chat.sim.oracle import Oracle

    if bundled is not None:
        from curiobot.scenes.bundled import load_bundled

        truth = load_bundled(bundled)
    else:
        from curiobot.scenes.generator import scene_for_seed

        assert objects is not None
        truth = scene_for_seed(objects, seed)
    return Oracle(truth, np.random.default_rng(seed))


def learned_words(lines: Sequence[str]) -> set[str]:
    """The label words of every "Learned: ..." line: what the robot acknowledged."""
    words: set[str] = set()
    for line in lines:
        if line.startswith("Learned: "):
            text = line.removeprefix("Learned: ").split(".")[0]
            words |= set(text.replace(",", " ").replace(" and ", " ").split())
    return words


def kb_words(path: Path) -> set[str]:
    """Every word of every label a knowledge file holds."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    labels = [m["label"] for m in doc["models"]] + [o["label"] for o in doc.get("objects", [])]
    return {w for label in labels for w in label.split()}


# --------------------------------------------------------------------------- in-process chats


class _Output(io.StringIO):
    """stdout that keeps whole lines, and can be made to fail like a closed pipe."""

    def __init__(
        self, close_after: int | None = None, on_line: Callable[[str], None] | None = None
    ) -> None:
        super().__init__()
        self.on_line = on_line
        self.lines: list[str] = []
        self._partial = ""
        self.close_after = close_after
        self.refused = 0

    def write(self, text: str) -> int:
        if self.close_after is not None and len(self.lines) >= self.close_after:
            self.refused += 1
            raise BrokenPipeError(32, "Broken pipe")
        self._partial += text
        *whole, self._partial = self._partial.split("\n")
        for line in whole:
            self.lines.append(line)
            if self.on_line is not None:
                self.on_line(line)
        return len(text)

    def isatty(self) -> bool:
        return False


class _ScriptedBytes(io.RawIOBase):
    """The human's side of a piped chat: answers the last question printed, line by line."""

    def __init__(self, harness: ChatRun) -> None:
        self._harness = harness
        self._buffer = b""

    def readable(self) -> bool:
        return True

    def readline(self, size: int | None = -1) -> bytes:  # type: ignore[override]
        if not self._buffer:
            reply = self._harness.next_reply()
            if reply is None:
                return b""
            self._buffer = reply.encode("utf-8") + b"\n"
        cut = len(self._buffer) if size is None or size < 0 else size
        out, self._buffer = self._buffer[:cut], self._buffer[cut:]
        return out


class _Stdin:
    def __init__(self, raw: _ScriptedBytes) -> None:
        self.buffer = raw

    def isatty(self) -> bool:
        return False


@dataclass
class ChatRun:
    """One in-process `curiobot chat`: its output lines, stderr and exit status."""

    oracle: object
    answers: int
    #: Replies typed as they are (commands, say), by the number of the reply they replace.
    typed: Mapping[int, str] = field(default_factory=dict)
    #: Called just before the reply of that number is given.
    actions: Mapping[int, Callable[[], None]] = field(default_factory=dict)
    close_stdout_after: int | None = None
    #: Called with every output line as it is printed.
    on_line: Callable[[str], None] | None = None
    out: _Output = field(init=False)
    code: int | None = None
    err: str = ""
    replies: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.out = _Output(self.close_stdout_after, self.on_line)

    @property
    def lines(self) -> list[str]:
        return self.out.lines

    def next_reply(self) -> str | None:
        n = len(self.replies)
        if n >= self.answers:
            return None
        action = self.actions.get(n)
        if action is not None:
            action()
        if n in self.typed:
            reply = self.typed[n]
        else:
            questions = [s for s in self.lines if s.startswith(QUESTION)]
            if not questions:
                return None
            reply = _sure(self.oracle, questions[-1])
        self.replies.append(reply)
        return reply


def _sure(oracle: object, question: str) -> str:
    """The oracle's answer said without a hedge: each reply of these runs teaches at once
    (a hedged one would be confirmed first, and the replies counted here would shift)."""
    for _ in range(50):
        reply = oracle.answer(question)  # type: ignore[attr-defined]
        if not reply.hedged:
            return str(reply.text)
    raise AssertionError(f"the oracle hedges every answer to {question!r}")


def run_chat(
    argv: Sequence[str],
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    *,
    oracle: object,
    answers: int,
    typed: Mapping[int, str] | None = None,
    actions: Mapping[int, Callable[[], None]] | None = None,
    close_stdout_after: int | None = None,
    on_line: Callable[[str], None] | None = None,
) -> ChatRun:
    """Run `curiobot ARGV` in this process with a scripted piped human; see the module doc."""
    from curiobot.chat.cli import main

    run = ChatRun(oracle, answers, typed or {}, actions or {}, close_stdout_after, on_line)
    monkeypatch.setattr(sys, "stdin", _Stdin(_ScriptedBytes(run)))
    monkeypatch.setattr(sys, "stdout", run.out)
    capsys.readouterr()
    run.code = main(list(argv))
    run.err = capsys.readouterr().err
    return run


def make_read_only(folder: Path) -> Callable[[], None]:
    """Make a folder unwritable, even for root (chattr +i); returns the undo."""
    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        return lambda: os.chmod(folder, 0o755)
    result = subprocess.run(["chattr", "+i", str(folder)], capture_output=True)
    if result.returncode != 0:
        pytest.skip("running as root and chattr +i is not available here")
    return lambda: subprocess.run(["chattr", "-i", str(folder)], check=False)


@contextlib.contextmanager
def read_only(folder: Path) -> Iterator[None]:
    undo = make_read_only(folder)
    try:
        yield
    finally:
        undo()


# --------------------------------------------------------------------------- the warm spawner


def spawn_env(tmp: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("COLORTERM",)}
    env.update(CURIOBOT_STATE_DIR=str(tmp / "state"), TMPDIR=str(tmp), PYTHONUNBUFFERED="1")
    env.update(extra)
    return env


class Zygote:
    """A warm process that forks real `curiobot` commands (tests/faults/_zygote.py)."""

    def __init__(self) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "_zygote.py")],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            bufsize=1,
        )
        self._replies: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        self._reply("ready", 180)  # warming up takes seconds, and longer on a busy machine

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self._replies.put(line.strip())

    def _reply(self, kind: str, timeout: float) -> list[str]:
        try:
            line = self._replies.get(timeout=timeout)
        except queue.Empty:
            raise AssertionError(f"the spawner gave no {kind!r} within {timeout} s") from None
        parts = line.split()
        assert parts[0] == kind, line
        return parts

    def spawn(
        self,
        argv: Sequence[str],
        cwd: Path,
        env: Mapping[str, str],
        *,
        stdin: Path | str = os.devnull,
        stdout: Path | str,
        stderr: Path | str,
        group: bool = False,
    ) -> int:
        request = {
            "argv": list(argv),
            "cwd": str(cwd),
            "env": dict(env),
            "stdin": str(stdin),
            "stdout": str(stdout),
            "stderr": str(stderr),
            "group": group,
        }
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return int(self._reply("started", 60)[1])

    def wait(self, pid: int, timeout: float = 60) -> int:
        parts = self._reply("exited", timeout)
        assert int(parts[1]) == pid, parts
        return int(parts[2])

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


_SHARED: list[Zygote] = []


def shared_zygote() -> Zygote:
    """One warm spawner for the whole test run (it takes seconds to warm up)."""
    if not _SHARED or _SHARED[0].proc.poll() is not None:
        import atexit

        _SHARED[:] = [Zygote()]
        atexit.register(_SHARED[0].close)
    return _SHARED[0]


def live_group_members(pgid: int) -> list[int]:
    """Processes of a process group that are still running (zombies do not count)."""
    alive = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        state, pgrp = fields[0], int(fields[2])
        if pgrp == pgid and state not in ("Z", "X"):
            alive.append(int(entry))
    return alive


def dead_pid() -> int:
    """The pid of a process that has just ended (for files that name their writer)."""
    child = subprocess.Popen(["true"])
    child.wait()
    return child.pid


def wait_for(predicate: Callable[[], bool], timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()
