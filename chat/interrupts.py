"""Interrupts: Ctrl-C (SIGINT) and SIGTERM stop the command, never pass for an answer.

Python turns SIGINT into KeyboardInterrupt; `handle_sigterm` makes SIGTERM
raise `Terminated`, a KeyboardInterrupt too, so that every `finally` and
every "interrupted: finish up" path runs the same for both. The command then
exits 130 or 143 (128 + the signal number, the shell's convention).

Batch workers are set up by `worker_signals`: they ignore SIGINT (a Ctrl-C
reaches the whole process group, and only the parent decides what to keep),
die at once on SIGTERM (the parent's pool terminates them that way), and on
Linux ask the kernel for SIGTERM when their parent dies, so that no worker is
left running when the parent is killed outright.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Iterator
from types import FrameType

#: The exit status of a command stopped by SIGINT and by SIGTERM.
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program was, like Ctrl-C's KeyboardInterrupt."""


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated


def handle_sigterm() -> None:
    """From now on, SIGTERM raises `Terminated` in the main thread."""
    with contextlib.suppress(ValueError):  # called off the main thread (an embedding program)
        signal.signal(signal.SIGTERM, _raise_terminated)


def exit_status(exc: BaseException) -> int:
    """130 for Ctrl-C, 143 for SIGTERM."""
    return EXIT_SIGTERM if isinstance(exc, Terminated) else EXIT_SIGINT


def signal_name(exc: BaseException) -> str:
    return "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"


@contextlib.contextmanager
def kept_signal_handlers() -> Iterator[None]:
    """Put the SIGINT and SIGTERM handlers back as they were when the block ends."""
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in saved.items():
            if handler is not None:
                with contextlib.suppress(ValueError, OSError):  # not the main thread
                    signal.signal(sig, handler)


def worker_signals() -> None:
    """In a batch worker process: ignore SIGINT, die on SIGTERM, and die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # forked with them held (see `deferred`)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            pr_set_pdeathsig = 1
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0)
        import multiprocessing

        parent = multiprocessing.parent_process()
        if parent is not None and os.getppid() != parent.pid:
            os._exit(1)  # the parent died before the request took effect


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for a few system calls that must not be cut in half.

    Used where a half-done step would leave files that look complete (batch's
    final renames); the signals are delivered as soon as the block ends.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
