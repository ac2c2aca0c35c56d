"""Reading an input file that a hostile or mistaken path may name.

A FIFO would block the read, /dev/zero would fill memory, and a file may grow
while it is read. `read_bounded` is the one reader that guards against all
three; every layer wraps its refusals in its own one-line error.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path


class FileRefused(Exception):
    """The file is there but is not read: not a regular file, or too large.

    `kind` is "not regular" or "too large"; `mode` is the file's st_mode and
    `size` the bytes it holds (at least) so that callers can word the error.
    """

    def __init__(self, kind: str, mode: int = 0, size: int = 0) -> None:
        super().__init__(kind)
        self.kind = kind
        self.mode = mode
        self.size = size

    @property
    def what_it_is(self) -> str:
        """A phrase for a file that is not regular: "a FIFO (named pipe)"."""
        if stat.S_ISDIR(self.mode):
            return "a directory"
        if stat.S_ISFIFO(self.mode):
            return "a FIFO (named pipe)"
        if stat.S_ISCHR(self.mode):
            return "a character device"
        if stat.S_ISBLK(self.mode):
            return "a block device"
        if stat.S_ISSOCK(self.mode):
            return "a socket"
        return "not a regular file"


def read_bounded(path: str | Path, limit: int) -> bytes:
    """The bytes of the regular file `path`, of at most `limit` bytes.

    The file is opened without blocking and checked with fstat on the open
    descriptor (so a FIFO swapped in after a check cannot block); the read stops
    one byte past the limit, so a growing file cannot fill memory either.
    FileNotFoundError and other OSErrors pass through; FileRefused says why a
    file that exists is not read.
    """
    flags = (
        os.O_RDONLY
        | getattr(os, "O_NONBLOCK", 0)
        | getattr(os, "O_CLOEXEC", 0)
        | getattr(os, "O_BINARY", 0)
    )
    fd = os.open(Path(path), flags)
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise FileRefused("not regular", mode=info.st_mode)
        if info.st_size > limit:
            raise FileRefused("too large", mode=info.st_mode, size=info.st_size)
        chunks: list[bytes] = []
        size = 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:  # it grew while we read
            raise FileRefused("too large", mode=info.st_mode, size=size)
        return b"".join(chunks)
    finally:
        os.close(fd)
