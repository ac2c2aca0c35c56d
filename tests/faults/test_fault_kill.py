"""The kill test: a chat with --kb is SIGKILLed at 50 random moments.

Each round starts a real `curiobot chat --kb F` (forked from a warm process,
so a start costs milliseconds, not seconds), answers its questions at once
with the simulated human's replies through a pipe, and kills it with SIGKILL
at a random moment: after a random number of its output lines plus a random
few milliseconds, so anywhere from start-up to mid-save. Everything the
chat printed before it died is still in the pipe; after each kill, every
label it acknowledged ("Learned: ...") must be in the file, and the file
must be whole, so that the next round starts from it. Each round is a new
generated scene; every ROUNDS_PER_FILE rounds a new file is begun, as by
then the robot knows most of the palette and would have little left to learn.
"""

from __future__ import annotations

import contextlib
import os
import random
import signal
import threading
import time
from pathlib import Path

from _reliability_support import (
    QUESTION,
    Zygote,
    dead_pid,
    is_check,
    kb_words,
    learned_words,
    oracle_for,
    shared_zygote,
    spawn_env,
)

KILLS = 50
ROUNDS_PER_FILE = 5
#: A round is killed after 0..MOST_LINES of its output lines ...
MOST_LINES = 14
#: ... and then 0..MOST_DELAY seconds more.
MOST_DELAY = 0.03


def _round(
    zygote: Zygote, tmp_path: Path, kb: Path, seed: int, after: int, delay: float
) -> tuple[list[str], int]:
    """One chat, killed `delay` s after its `after`-th line; (its lines, its exit status)."""
    fifo_in, fifo_out = tmp_path / f"in{seed}", tmp_path / f"out{seed}"
    os.mkfifo(fifo_in)
    os.mkfifo(fifo_out)
    argv = ["chat", "--kb", str(kb), "--objects", "12", "--seed", str(seed), "--knows", ""]
    pid = zygote.spawn(argv, tmp_path, spawn_env(tmp_path), stdin=fifo_in, stdout=fifo_out,
                       stderr=tmp_path / "stderr.txt")  # fmt: skip
    oracle = oracle_for(12, seed)
    lines: list[str] = []
    reached = threading.Event()
    writer = open(fifo_in, "w", buffering=1)  # noqa: SIM115  (closed below, after the kill)
    reader = open(fifo_out)  # noqa: SIM115

    def converse() -> None:
        question = ""
        try:
            for raw in reader:
                line = raw.rstrip("\n")
                lines.append(line)
                if len(lines) >= after:
                    reached.set()
                if line.startswith(QUESTION):
                    question = line
                    writer.write(oracle.answer(line).text + "\n")
                elif is_check(line) and question:  # a hedged answer's confirmation
                    writer.write(oracle.answer(question).text + "\n")
        except (BrokenPipeError, OSError, ValueError):
            pass  # the chat died while we wrote
        finally:
            reached.set()  # the chat has ended: no need to wait longer

    talk = threading.Thread(target=converse, daemon=True)
    talk.start()
    if after:
        reached.wait(timeout=10)  # or the chat ended first
    time.sleep(delay)
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    status = zygote.wait(pid)
    talk.join(timeout=10)
    for stream in (writer, reader):
        with contextlib.suppress(OSError):
            stream.close()
    return lines, status


def test_every_acknowledged_answer_survives_sigkill(tmp_path: Path) -> None:
    rng = random.Random(11)
    zygote = shared_zygote()
    killed = taught = 0
    acknowledged: set[str] = set()
    kb = tmp_path / "kb0.json"
    for n in range(KILLS):
        if n % ROUNDS_PER_FILE == 0:
            kb = tmp_path / f"kb{n}.json"
            taught += len(acknowledged)
            acknowledged = set()
        after, delay = rng.randint(0, MOST_LINES), rng.uniform(0, MOST_DELAY)
        lines, status = _round(zygote, tmp_path, kb, seed=n, after=after, delay=delay)
        assert status in (0, -signal.SIGKILL), (status, lines[-3:])
        killed += status == -signal.SIGKILL
        acknowledged |= learned_words(lines)
        if acknowledged:
            # Whole (it parses) and complete: every acknowledged label is in it.
            missing = acknowledged - kb_words(kb)
            assert not missing, f"round {n}: acknowledged but not saved: {missing}"
        err = (tmp_path / "stderr.txt").read_text()
        assert "error" not in err and "Traceback" not in err, err
    assert killed >= KILLS * 0.7  # most rounds really were cut short
    assert taught >= 30  # and they taught a lot between them
    # A save killed mid-write leaves a temp file; the next start removes it.
    stale = tmp_path / f".{kb.name}.curiobot-{dead_pid()}-k1ll3d__.tmp"
    stale.write_text('{"half": ')
    out, err = tmp_path / "last.txt", tmp_path / "stderr.txt"
    pid = zygote.spawn(["chat", "--kb", str(kb)], tmp_path, spawn_env(tmp_path), stdout=out,
                       stderr=err)  # fmt: skip
    assert zygote.wait(pid) == 0
    assert not stale.exists() and not list(tmp_path.glob(f".{kb.name}.*.tmp"))
    assert acknowledged <= kb_words(kb)
