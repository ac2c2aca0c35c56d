"""Kill bench: signals during --kb saves; no acknowledged label may be missing.

Each try starts a real `curiobot chat --kb F` (forked from a warm process,
tests/faults/_zygote.py) on a large knowledge file, so that each save takes a
while (reading, merging and writing a few thousand models), answers its
questions through a pipe with the simulated human's replies, and sends it a
signal during the save of one of its first answers:

- "write" tries strike the moment the save's temp file appears (the write,
  fsync and rename);
- "window" tries strike at a uniformly random moment between a reply and the
  time its acknowledgement takes (measured first), which is mostly the save.

The signals take turns: SIGINT, SIGTERM, SIGKILL. After each try:

- every label the chat acknowledged ("Learned: ...") must be in the file;
- the file must parse as a knowledge file (not corrupt);
- if the chat said "What I know is saved in F", everything it listed as
  learned must be in F;
- SIGINT ends with 130, SIGTERM with 143 (or 0 if the chat had ended), and
  neither leaves a temp file or a traceback.

    python bench/kill_saves.py [--tries 200] [--models 5000] [--seed 0]

Prints the figures; exits 1 if any check failed.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import random
import shutil
import signal
import statistics
import sys
import tempfile
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "faults"))

from _reliability_support import (  # noqa: E402
    QUESTION,
    Zygote,
    is_check,
    learned_words,
    oracle_for,
    spawn_env,
)

OBJECTS = 12
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)
EXPECTED = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}


def big_knowledge_file(path: Path, models: int) -> None:
    """A knowledge file of `models` colour models that match no colour of a scene."""
    from curiobot.chat.persistence import knowledge_bytes
    from curiobot.core.memory import Memory, Model

    far = tuple(
        Model("color", f"tone{i:05d}", (3.0 + (i % 7) * 0.01, 120.0, -120.0)) for i in range(models)
    )
    path.write_bytes(knowledge_bytes(Memory(far)))


def labels_in(path: Path) -> set[str] | None:
    """Every word of every label in a knowledge file; None if it is not one (corrupt)."""
    from curiobot.core.memory import Memory

    try:
        memory = Memory.from_text(path.read_text(encoding="utf-8"))
    except Exception:  # any reason it does not read back is corruption
        return None
    labels = [m.label for m in memory.models] + [o.label for o in memory.objects]
    return {w for label in labels for w in label.split()}


@dataclass
class Chat:
    """One chat through two FIFOs, answered by the simulated human on a thread."""

    zygote: Zygote
    work: Path
    kb: Path
    seed: int
    lines: list[str] = field(default_factory=list)
    sent: dict[int, float] = field(default_factory=dict)
    acked: dict[int, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.fifo_in, self.fifo_out = self.work / "in", self.work / "out"
        for fifo in (self.fifo_in, self.fifo_out):
            with contextlib.suppress(FileNotFoundError):
                fifo.unlink()
            os.mkfifo(fifo)
        self.stderr = self.work / "stderr.txt"
        self.stderr.write_text("")
        argv = ["chat", "--kb", str(self.kb), "--objects", str(OBJECTS), "--seed",
                str(self.seed), "--knows", ""]  # fmt: skip
        self.pid = self.zygote.spawn(argv, self.work, spawn_env(self.work), stdin=self.fifo_in,
                                     stdout=self.fifo_out, stderr=self.stderr)  # fmt: skip
        self.oracle = oracle_for(OBJECTS, self.seed)
        self.replied = {n: threading.Event() for n in range(1, 50)}
        self.writer = open(self.fifo_in, "w", buffering=1)  # noqa: SIM115
        self.reader = open(self.fifo_out)  # noqa: SIM115
        self.thread = threading.Thread(target=self._converse, daemon=True)
        self.thread.start()

    def _converse(self) -> None:
        question, replies = "", 0
        try:
            for raw in self.reader:
                line = raw.rstrip("\n")
                self.lines.append(line)
                if line.startswith("Learned: ") and replies not in self.acked:
                    self.acked[replies] = time.monotonic()
                if line.startswith(QUESTION):
                    question = line
                    replies += 1
                    self.writer.write(self.oracle.answer(line).text + "\n")
                    self.sent[replies] = time.monotonic()
                    if replies in self.replied:
                        self.replied[replies].set()
                elif is_check(line) and question:  # a hedged answer's confirmation
                    self.writer.write(self.oracle.answer(question).text + "\n")
        except (BrokenPipeError, OSError, ValueError):
            pass  # the chat died while we wrote
        finally:
            for event in self.replied.values():
                event.set()

    def temp_files(self) -> list[Path]:
        return list(self.kb.parent.glob(f".{self.kb.name}.curiobot-*.tmp"))

    def finish(self, timeout: float = 300) -> int:
        status = self.zygote.wait(self.pid, timeout=timeout)
        self.thread.join(timeout=30)
        for stream in (self.writer, self.reader):
            with contextlib.suppress(OSError):
                stream.close()
        return status


def measure_ack(zygote: Zygote, work: Path, base: Path, answers: int = 3) -> float:
    """The median time from a reply to its "Learned:" line, with no signal."""
    kb = work / "warm.json"
    shutil.copyfile(base, kb)
    chat = Chat(zygote, work, kb, seed=10_000)
    chat.replied[answers + 1].wait(timeout=300)
    with contextlib.suppress(ProcessLookupError):
        os.kill(chat.pid, signal.SIGKILL)
    chat.finish()
    spans = [chat.acked[n] - chat.sent[n] for n in chat.sent if n in chat.acked]
    return statistics.median(spans) if spans else 0.5


@dataclass
class Figures:
    tries: int = 0
    by_signal: Counter = field(default_factory=Counter)
    struck_in_write: int = 0
    struck_before_ack: int = 0
    acknowledged: int = 0
    missing: int = 0
    corrupt: int = 0
    false_saved: int = 0
    bad_status: int = 0
    leftover_temps: int = 0
    tracebacks: int = 0
    ack_span: float = 0.0
    failures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        bad = (self.missing, self.corrupt, self.false_saved, self.bad_status,
               self.leftover_temps, self.tracebacks)  # fmt: skip
        return not any(bad)


def one_try(
    zygote: Zygote, work: Path, base: Path, n: int, rng: random.Random, ack_span: float,
    figures: Figures, mode: str | None = None,
) -> None:  # fmt: skip
    """Run try `n` and add what it shows to `figures`."""
    sig = SIGNALS[n % len(SIGNALS)]
    mode = mode or ("write" if n % 2 == 0 else "window")
    kb = work / f"kb{n}.json"
    shutil.copyfile(base, kb)
    chat = Chat(zygote, work, kb, seed=n)
    k = rng.randint(1, 3)  # the reply whose save is struck
    chat.replied[k].wait(timeout=300)
    if mode == "write":
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and k not in chat.acked and chat.thread.is_alive():
            if chat.temp_files():
                figures.struck_in_write += 1
                break
            time.sleep(0.0005)
    else:
        time.sleep(rng.uniform(0.0, ack_span))
    with contextlib.suppress(ProcessLookupError):
        os.kill(chat.pid, sig)
    status = chat.finish()
    figures.tries += 1
    figures.by_signal[signal.Signals(sig).name] += 1
    if k not in chat.acked:
        figures.struck_before_ack += 1
    acknowledged = learned_words(chat.lines)
    figures.acknowledged += len(acknowledged)
    held = labels_in(kb)
    where = f"try {n} ({signal.Signals(sig).name}, {mode}, reply {k})"
    if held is None:
        figures.corrupt += 1
        figures.failures.append(f"{where}: the file does not read back")
        held = set()
    missing = acknowledged - held
    if missing:
        figures.missing += len(missing)
        figures.failures.append(f"{where}: acknowledged but not in the file: {sorted(missing)}")
    if f"What I know is saved in {kb}." in chat.lines:
        listed = [s for s in chat.lines if s.startswith("What I learned: ")]
        words = set(listed[-1].removeprefix("What I learned: ").rstrip(".").replace(
            ",", " ").replace(" and ", " ").split()) if listed else set()  # fmt: skip
        if words - held:
            figures.false_saved += 1
            figures.failures.append(f"{where}: said saved, lacks {sorted(words - held)}")
    if status not in (EXPECTED[sig], 0):
        figures.bad_status += 1
        figures.failures.append(f"{where}: exit status {status}")
    if sig != signal.SIGKILL and chat.temp_files():
        figures.leftover_temps += 1
        figures.failures.append(f"{where}: a temp file is left")
    err = chat.stderr.read_text(errors="replace")
    if "Traceback" in err:
        figures.tracebacks += 1
        figures.failures.append(f"{where}: a traceback: {err[-300:]}")
    for path in (kb, *chat.temp_files()):
        with contextlib.suppress(OSError):
            path.unlink()


def run(
    tries: int,
    models: int,
    seed: int,
    modes: tuple[str, ...] | None = None,
    zygote: Zygote | None = None,
) -> Figures:
    """`tries` tries on a knowledge file of `models` models; the figures.

    `modes` fixes the tries' modes in turn (the test uses "write" only: its
    strike waits for an event, the temp file, not for a random delay);
    `zygote` is a warm spawner to use instead of starting one.
    """
    rng = random.Random(seed)
    figures = Figures()
    with tempfile.TemporaryDirectory(prefix="curiobot-kill-saves-") as tmp:
        work = Path(tmp)
        base = work / "base.json"
        big_knowledge_file(base, models)
        spawner = zygote if zygote is not None else Zygote()
        try:
            span = 0.0 if modes == ("write",) else measure_ack(spawner, work, base)
            figures.ack_span = span
            for n in range(tries):
                mode = None if modes is None else modes[n % len(modes)]
                one_try(spawner, work, base, n, rng, span, figures, mode)
        finally:
            if zygote is None:
                spawner.close()
    return figures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tries", type=int, default=200)
    parser.add_argument("--models", type=int, default=5000, help="models in the knowledge file")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    started = time.monotonic()
    f = run(args.tries, args.models, args.seed)
    size = args.models
    print(f"kill bench: {f.tries} tries, signals during --kb saves of a {size}-model file")
    print(f"  reply to acknowledgement, median without a signal: {f.ack_span:.2f} s")
    print(f"  signals: {', '.join(f'{k} {v}' for k, v in sorted(f.by_signal.items()))}")
    print(f"  struck while the save's temp file existed: {f.struck_in_write}")
    print(f"  struck before the answer was acknowledged: {f.struck_before_ack}")
    print(f"  acknowledged labels: {f.acknowledged}, missing from the file: {f.missing}")
    print(f"  corrupt files: {f.corrupt}")
    print(f"  'saved' said of a file that lacked a label: {f.false_saved}")
    print(f"  wrong exit statuses: {f.bad_status}, temp files left (SIGINT/SIGTERM): "
          f"{f.leftover_temps}, tracebacks: {f.tracebacks}")  # fmt: skip
    print(f"  {time.monotonic() - started:.0f} s")
    for line in f.failures[:20]:
        print(f"  FAIL {line}")
    return 0 if f.ok else 1


if __name__ == "__main__":
    sys.exit(main())
