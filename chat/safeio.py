"""Careful file handling for everything a person's teaching depends on.

- `read_regular` opens a file without blocking and refuses anything that is
  not a regular file (a FIFO would hang the read, /dev/zero would fill
  memory), with a size limit, so that a hostile path is one clear error.
- `atomic_write_bytes` replaces a file so that a reader (or a crash) sees the
  old file or the new one, never half; it writes through a symlink to its
  target instead of replacing the link.
- `check_distinct` refuses outputs that would overwrite an input or another
  output (`--kb F --record F`), before anything is written.
- `lock_file` takes the lock that keeps two sessions off one knowledge file.
- `remove_at_exit` deletes the program's temporary folders when it ends.
"""

from __future__ import annotations

import atexit
import contextlib
import glob
import json
import os
import re
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from curiobot.chat.errors import UsageError
from curiobot.scenes.files import FileRefused, read_bounded

if TYPE_CHECKING:
    from filelock import BaseFileLock

#: What atomic writes name their temp files: ".NAME.curiobot-<pid>-<random>.tmp" beside
#: NAME. The marker and the writer's pid tell a temp file of ours, left by a write that
#: was killed, from a person's own ".NAME.something.tmp", which is never touched.
TEMP_SUFFIX = ".tmp"
TEMP_MARK = "curiobot"


def reason(exc: OSError) -> str:
    """An OSError as a short phrase: "Permission denied", "No space left on device"."""
    return exc.strerror or str(exc) or type(exc).__name__


def read_regular(path: Path, what: str, max_bytes: int) -> bytes:
    """The bytes of a regular file of at most `max_bytes` (see scenes.files).

    FileNotFoundError passes through (a missing file may be fine to the
    caller); anything else that is wrong is a one-line UsageError.
    """
    try:
        return read_bounded(path, max_bytes)
    except FileNotFoundError:
        raise
    except FileRefused as exc:
        raise UsageError(_refusal(what, Path(path), exc, max_bytes)) from None
    except OSError as exc:
        raise UsageError(f"cannot read {what} {path}: {reason(exc)}") from None


def _refusal(what: str, path: Path, exc: FileRefused, limit: int) -> str:
    if exc.kind == "too large":
        return f"{what} {path} is too large ({exc.size:,} bytes; the limit is {limit:,})"
    return f"{what} {path} is {exc.what_it_is}, not a regular file"


def write_target(path: Path) -> Path:
    """Where writing `path` really goes: through any symlinks, to the file they name."""
    return Path(os.path.realpath(path))


def temp_prefix(target: Path, pid: int | None = None) -> str:
    """The start of the name of a temp file this process writes beside `target`."""
    return f".{target.name}.{TEMP_MARK}-{os.getpid() if pid is None else pid}-"


def temp_pattern(target: Path) -> str:
    """The glob of the temp files `atomic_write_bytes` leaves if it is killed mid-write."""
    return os.path.join(
        glob.escape(str(target.parent)),
        f".{glob.escape(target.name)}.{TEMP_MARK}-*{TEMP_SUFFIX}",
    )


def _temp_writer(target: Path, name: str) -> int | None:
    """The pid in the name of one of our temp files beside `target`; None if it is not one."""
    match = re.fullmatch(
        rf"\.{re.escape(target.name)}\.{TEMP_MARK}-([0-9]{{1,10}})-[A-Za-z0-9_]+"
        + re.escape(TEMP_SUFFIX),
        name,
    )
    return None if match is None else int(match.group(1))


def pid_alive(pid: int) -> bool:
    """Whether a process of that id runs (one of another user counts)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def remove_stale_temps(target: Path) -> int:
    """Delete temp files a killed write of ours left beside `target`; how many.

    Only files of our own naming are touched (`temp_prefix`: the marker and
    the writer's pid), and only when that writer is no longer running (or is
    this process, which writes none at this moment): a person's own
    ".NAME.x.tmp" stays, and so does the temp file of a write still going on.
    """
    removed = 0
    for name in glob.glob(temp_pattern(target)):
        p = Path(name)
        pid = _temp_writer(target, p.name)
        if pid is None or (pid != os.getpid() and pid_alive(pid)):
            continue
        if p.is_symlink() or not p.is_file():
            continue
        with contextlib.suppress(OSError):
            p.unlink()
            removed += 1
    return removed


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Replace the file `path` names with `data`, atomically; returns the file written.

    A symlink is followed, so the link stays and its target is replaced. The
    temp file lives beside the target because `os.replace` is atomic only
    within one file system; it is fsynced before the rename, and the folder
    after it, so that a crash right after a save keeps the save. A new file
    gets the usual umask permissions (mkstemp's 0600 would surprise a user);
    an existing file keeps its mode. OSError is raised for the caller to report.
    """
    target = write_target(path)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=temp_prefix(target),
                                    suffix=TEMP_SUFFIX)  # fmt: skip
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        try:
            mode = target.stat().st_mode & 0o777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(target.parent)
    return target


def _fsync_dir(directory: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _umask() -> int:
    # The only portable way to read the umask is to set it and put it back.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# --------------------------------------------------------------------------- paths


#: How a session keeps other sessions off one of its outputs (chat.outputs): "hold"
#: its lock for the session, "check" that no other session holds it (a log, which
#: several may append to), or "none" (the knowledge file, locked by chat.persistence
#: itself, and the files of the session's private temp folder).
Guard = Literal["hold", "check", "none"]


@dataclass(frozen=True, slots=True)
class FileUse:
    """A file a command touches: the option that names it, and whether it is written."""

    option: str
    path: Path
    written: bool
    guard: Guard = "hold"


def same_file(a: Path, b: Path) -> bool:
    """Whether two paths name one file (through symlinks and hard links)."""
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_distinct(uses: Sequence[FileUse]) -> None:
    """Refuse, before anything is written, an output that is an input or another output.

    `uses` lists inputs first: the message names the later use as the one
    that would destroy the earlier.
    """
    for i, first in enumerate(uses):
        for second in uses[i + 1 :]:
            if (first.written or second.written) and same_file(first.path, second.path):
                raise UsageError(
                    f"{second.option} {second.path} is the same file as {first.option} "
                    f"{first.path}; writing it would destroy that file (nothing was written)"
                )


def check_output_path(path: Path, what: str, *, make_parents: bool = False) -> None:
    """Fail early, with one line, when `path` could never be written.

    With `make_parents`, a missing folder is fine if it can be made: the
    nearest folder that exists must be writable and nothing on the way may
    be a file.
    """
    path = Path(path)
    parent = path.parent
    if path.is_dir():
        raise UsageError(f"{what} {path} is a directory")
    if path.is_symlink():
        # Written through to its target, whose folder must exist: a dangling link
        # names a file to write, never a tree of folders to make.
        target = write_target(path)
        if not target.parent.is_dir():
            raise UsageError(
                f"cannot write {what} {path}: it is a symbolic link to {target}, "
                f"whose folder {target.parent} does not exist"
            )
        if target.is_dir():
            raise UsageError(f"{what} {path} is a symbolic link to the directory {target}")
        parent = target.parent
        make_parents = False
    if parent.is_dir():
        if not os.access(parent, os.W_OK | os.X_OK):
            raise UsageError(f"cannot write {what} {path}: directory {parent} is not writable")
        return
    if not make_parents:
        raise UsageError(f"cannot write {what} {path}: directory {parent} does not exist")
    ancestor = parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UsageError(f"cannot make the folder for {what} {path}: {ancestor} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise UsageError(
            f"cannot make the folder for {what} {path}: directory {ancestor} is not writable"
        )


def make_parent(path: Path, what: str) -> None:
    """Make the folder `path` goes in; a failure is one line."""
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot make the folder for {what} {path}: {reason(exc)}") from None


def probe_directory(directory: Path, what: str) -> None:
    """Make sure a file can really be created in `directory` (os.access is no proof for root)."""
    try:
        fd, name = tempfile.mkstemp(dir=directory, prefix=".curiobot-probe-")
    except OSError as exc:
        raise UsageError(f"cannot write in {what} {directory}: {reason(exc)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)


# --------------------------------------------------------------------------- locks


class FileInUse(UsageError):
    """The file is locked by another curiobot session."""


def lock_path(target: Path) -> Path:
    """The lock file of a file: a hidden sibling, ".NAME.lock"."""
    return target.parent / f".{target.name}.lock"


def lock_file(target: Path, what: str, shown: Path | None = None) -> BaseFileLock:
    """Hold the lock of `target` (no waiting); a file in use is a one-line UsageError.

    The lock file stays after release on purpose: deleting it would let a
    third process lock a new file while a second still waits on the old one.
    """
    from filelock import FileLock, Timeout

    name = shown if shown is not None else target
    if not target.parent.is_dir():  # filelock would make the folders: never a tree of them
        raise UsageError(f"cannot lock {what} {name}: folder {target.parent} does not exist")
    lock = FileLock(str(lock_path(target)), timeout=0)
    try:
        lock.acquire()
    except Timeout:
        raise FileInUse(
            f"{what} {name} is in use by another curiobot session; "
            "wait for it to end, or use another file"
        ) from None
    except OSError as exc:
        raise UsageError(f"cannot lock {what} {name}: {reason(exc)}") from None
    return lock


# --------------------------------------------------------------------------- temp folders

#: A session's temp folder: $TMPDIR/curiobot-<session id>, marked with its owner.
SCRATCH_PREFIX = "curiobot-"
#: The marker file inside it: {"curiobot": "scratch", "pid": ..., "started": ...}.
SCRATCH_MARK = ".curiobot-owner"

_AT_EXIT: list[Path] = []


def scratch_path(name: str) -> Path:
    """Where the temp folder `name` of a session goes ($TMPDIR/curiobot-NAME)."""
    return Path(tempfile.gettempdir()) / f"{SCRATCH_PREFIX}{name}"


def scratch_folder(name: str) -> Path:
    """Make a private temp folder, marked as this process's, removed when the program ends.

    A SIGKILL leaves it behind; `remove_stale_scratch`, at the next start,
    removes it by its marker once its owner is gone.
    """
    folder = remove_at_exit(scratch_path(name))
    try:
        folder.mkdir(mode=0o700)
        mark = {"curiobot": "scratch", "pid": os.getpid(), "started": _started(os.getpid())}
        (folder / SCRATCH_MARK).write_text(json.dumps(mark), encoding="utf-8")
    except OSError as exc:
        raise UsageError(f"cannot make the temp folder {folder}: {reason(exc)}") from None
    return folder


def _started(pid: int) -> int | None:
    """When a process started (clock ticks since boot, Linux), to tell a reused pid apart."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text(encoding="ascii", errors="replace")
        return int(stat[stat.rindex(")") + 2 :].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _owner_alive(pid: int, started: int | None) -> bool:
    if not pid_alive(pid):
        return False
    now = _started(pid)
    return started is None or now is None or now == started


def remove_stale_scratch() -> int:
    """Delete temp folders of ours whose process has gone (a SIGKILL left them); how many.

    A folder counts as ours only with our marker inside, written by this
    user, and naming a process that no longer runs (or a pid now reused by
    another process, told apart by its start time). Nothing else in $TMPDIR
    is touched.
    """
    removed = 0
    for name in glob.glob(os.path.join(glob.escape(tempfile.gettempdir()), SCRATCH_PREFIX + "*")):
        folder = Path(name)
        try:
            if folder.is_symlink() or not folder.is_dir() or folder.stat().st_uid != os.getuid():
                continue
            mark = json.loads(read_bounded(folder / SCRATCH_MARK, 4096))
        except (OSError, FileRefused, ValueError):
            continue
        if not isinstance(mark, dict) or mark.get("curiobot") != "scratch":
            continue
        pid, started = mark.get("pid"), mark.get("started")
        if not isinstance(pid, int) or not (started is None or isinstance(started, int)):
            continue
        if _owner_alive(pid, started):  # this process's own folder too
            continue
        shutil.rmtree(folder, ignore_errors=True)
        removed += not folder.exists()
    return removed


def remove_at_exit(path: Path) -> Path:
    """Delete the folder `path` when the program ends (it need not exist yet)."""
    if not _AT_EXIT:
        atexit.register(remove_temporary)
    _AT_EXIT.append(Path(path))
    return Path(path)


def remove_temporary() -> None:
    """Delete every folder handed to `remove_at_exit` so far."""
    while _AT_EXIT:
        shutil.rmtree(_AT_EXIT.pop(), ignore_errors=True)
