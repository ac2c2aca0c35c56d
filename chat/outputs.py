"""Every file a chat session writes, known before it starts, and one rule for all of them.

Why this module exists: a session writes several files (the knowledge file,
the event log, the --record transcript and its knowledge copy, the pictures,
and whatever /save names), and each used to guard itself. The guards did not
meet: a /save could land on the transcript or a picture that the session
wrote over later, after saying "saved"; a /save from a second session could
overwrite a knowledge file the first one held locked, which then dropped the
labels it had saved. Here the guards are one:

- `SessionFiles` lists, before the session starts, every file it reads and
  every file it will write (`FileUse`); `check` refuses an output that is an
  input or another output (`--kb F --png F`), before anything is written.
- `hold` then keeps other sessions off the session's outputs for as long as
  it runs: it holds the lock (a hidden ".NAME.lock" beside the file, as the
  knowledge file has) of every file it writes whole, and refuses one another
  session holds. The event log is appended to by design (the sessions of a
  study may share one), so it is only checked, not held; the knowledge file is
  locked by chat.persistence itself, and files in the session's private temp
  folder need no lock.
- `use_of` and `claimed` are the one gate of /save: a target that is one of
  the session's own files is refused, naming which; any other is written
  under its lock, so that a file another session holds is never written.

chat.session builds the list; chat.persistence (/save) asks it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat import safeio
from curiobot.chat.errors import UsageError
from curiobot.chat.safeio import FileUse

if TYPE_CHECKING:
    from filelock import BaseFileLock

__all__ = ["FileUse", "HeldFiles", "SessionFiles", "claimed", "held_elsewhere"]


@dataclass(frozen=True, slots=True)
class SessionFiles:
    """The files of one session: its inputs first, then its outputs, in the order of the options."""

    uses: tuple[FileUse, ...]

    def check(self) -> None:
        """Refuse an output that is an input or another output (one line, nothing written)."""
        safeio.check_distinct(self.uses)

    def use_of(self, path: Path) -> FileUse | None:
        """The session's own use of `path` (through links), if it is one of its files."""
        for use in self.uses:
            if safeio.same_file(use.path, path):
                return use
        return None

    def hold(self) -> HeldFiles:
        """Hold the lock of every output written whole; refuse one another session holds."""
        held = HeldFiles([])
        try:
            for use in self.uses:
                if not use.written:
                    continue
                if use.guard == "hold":
                    target = safeio.write_target(use.path)
                    safeio.make_parent(target, use.option)
                    held.locks.append(safeio.lock_file(target, use.option, shown=use.path))
                elif use.guard == "check" and held_elsewhere(use.path):
                    raise UsageError(_in_use(use.option, use.path))
        except BaseException:
            held.release()
            raise
        return held


def _in_use(what: str, path: Path) -> str:
    return (
        f"{what} {path} is in use by another curiobot session; "
        "wait for it to end, or use another file"
    )


@dataclass
class HeldFiles:
    """The locks a session holds on its outputs, released when it ends."""

    locks: list[BaseFileLock]

    def release(self) -> None:
        while self.locks:
            with contextlib.suppress(OSError):
                self.locks.pop().release()


def held_elsewhere(path: Path) -> bool:
    """Whether another session holds the lock of `path` (no lock file: nobody does)."""
    target = safeio.write_target(path)
    if not safeio.lock_path(target).exists():
        return False
    try:
        lock = safeio.lock_file(target, "file")
    except safeio.FileInUse:
        return True
    lock.release()
    return False


@contextlib.contextmanager
def claimed(path: Path, what: str) -> Iterator[None]:
    """Write `path` under its lock: a UsageError if another session holds it."""
    target = safeio.write_target(path)
    lock = safeio.lock_file(target, what, shown=path)
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            lock.release()
