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

`deferred` holds both signals back while a step must not be cut in half (a
knowledge file's save, a batch's final renames) and acts on them when it
ends; `settle` ignores them once a command's work is complete and in place.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType

#: The exit status of a command stopped by SIGINT and by SIGTERM.
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


#: The signals a command stops on (and that `deferred` holds back).
HELD_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program was, like Ctrl-C's KeyboardInterrupt."""


class Interrupted(KeyboardInterrupt):
    """A SIGINT sent from outside while the terminal prompt waits.

    prompt_toolkit turns that signal into a key press; the chat's prompt binds
    it to this, so that it is told apart from Ctrl-C typed at the prompt (which
    ends the session like /quit).
    """


def from_outside(exc: BaseException) -> bool:
    """Whether an interrupt was a signal (SIGTERM, or a SIGINT at the prompt), not a key."""
    return isinstance(exc, Terminated | Interrupted)


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated


def handle_sigterm() -> None:
    """From now on, SIGTERM raises `Terminated` in the main thread.

    It also installs `_redeliver_swallowed` as sys.unraisablehook, so that
    neither signal is lost where Python cannot raise it (see there).
    """
    with contextlib.suppress(ValueError):  # called off the main thread (an embedding program)
        signal.signal(signal.SIGTERM, _raise_terminated)
    if sys.unraisablehook is not _redeliver_swallowed:
        global _previous_hook
        _previous_hook = sys.unraisablehook
        sys.unraisablehook = _redeliver_swallowed


#: How long a swallowed signal waits before it is sent again (the callback has returned).
REDELIVERY_DELAY = 0.01

_previous_hook = sys.unraisablehook


def _redeliver_swallowed(unraisable: sys.UnraisableHookArgs) -> None:
    """A signal that struck inside a weakref callback or a __del__ is sent again.

    Python runs a signal's handler between any two bytecodes, a garbage
    collector's callback included; an exception raised there cannot reach
    the program, so Python prints "Exception ignored in: ..." with a
    traceback and drops it, and the signal is lost: the session would go on
    after a SIGTERM. This hook takes such a KeyboardInterrupt (Ctrl-C's, or
    SIGTERM's `Terminated`), prints nothing, and sends the same signal to
    the process again a moment later, from a thread, once the callback has
    returned; it is then acted on where the program can act on it.
    Any other unraisable exception goes to the hook there was before.
    """
    exc = unraisable.exc_value
    if not isinstance(exc, KeyboardInterrupt):
        _previous_hook(unraisable)
        return
    sig = signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT

    def again() -> None:
        import time

        time.sleep(REDELIVERY_DELAY)
        signal.pthread_kill(threading.main_thread().ident or 0, sig)

    threading.Thread(target=again, name="curiobot-signal-again", daemon=True).start()


def exit_status(exc: BaseException) -> int:
    """130 for Ctrl-C, 143 for SIGTERM."""
    return EXIT_SIGTERM if isinstance(exc, Terminated) else EXIT_SIGINT


def signal_name(exc: BaseException) -> str:
    return "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"


_settled = False


def settle() -> None:
    """The command's work is complete and in place: ignore SIGINT and SIGTERM from now on.

    A batch calls it once its results are committed: an exit 130 after that
    would say the results are not complete. For the program itself
    (`kept_signal_handlers(program=True)`) they stay ignored until it exits.
    """
    global _settled
    for sig in HELD_SIGNALS:
        with contextlib.suppress(ValueError, OSError):  # not the main thread
            signal.signal(sig, signal.SIG_IGN)
    _settled = True


@contextlib.contextmanager
def kept_signal_handlers(*, program: bool = False) -> Iterator[None]:
    """Put the SIGINT and SIGTERM handlers back as they were when the block ends.

    For a caller in this process (a test, an embedding program) they always
    are. For the program itself (`program=True`) they are not once the command
    has settled (`settle`): the few moments before the process exits would
    otherwise be a window in which a signal kills it, silently, after its work
    was done.
    """
    global _settled
    _settled = False
    saved = {sig: signal.getsignal(sig) for sig in HELD_SIGNALS}
    try:
        yield
    finally:
        if not (program and _settled):
            for sig, handler in saved.items():
                if handler is not None:
                    with contextlib.suppress(ValueError, OSError):  # not the main thread
                        signal.signal(sig, handler)
        _settled = False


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
    """Hold SIGINT and SIGTERM back while a step must not be cut in half; then act on them.

    Used where a half-done step would leave a file that looks complete, or a
    save reported wrongly: a knowledge file's save (read, merge, write,
    rename, and the session's note of what is on disk), a batch's final
    renames, the forking of batch workers. When the block ends, each signal
    that came meanwhile is acted on as if it had come then.

    Two layers hold them. The signals are blocked (pthread_sigmask), so that a
    process forked inside the block starts with them blocked. And in the main
    thread the Python handlers are swapped for one that only notes the signal:
    a signal blocked here is still delivered through any other thread that
    does not block it (the parser's loading thread, a Dask client's), and
    Python then runs the handler in the main thread, in the middle of the
    step. At the end the handlers are put back, unless the block installed
    its own (a batch ignores signals once its results are committed), and the
    signals noted are raised again, for whichever handler is in place.
    """
    noted: list[int] = []

    def note(signum: int, frame: FrameType | None) -> None:
        noted.append(signum)

    swapped: dict[signal.Signals, object] = {}
    if threading.current_thread() is threading.main_thread():
        for sig in HELD_SIGNALS:
            handler = signal.getsignal(sig)
            if handler is None:  # installed outside Python: it could not be put back
                continue
            with contextlib.suppress(ValueError, OSError):
                signal.signal(sig, note)
                swapped[sig] = handler
    old = None
    if hasattr(signal, "pthread_sigmask"):
        old = signal.pthread_sigmask(signal.SIG_BLOCK, set(HELD_SIGNALS))
    try:
        yield
    finally:
        for sig, handler in swapped.items():
            if signal.getsignal(sig) is note:  # else the block put in a handler of its own
                signal.signal(sig, handler)  # type: ignore[arg-type]
        if old is not None:
            # Any signal still pending reaches the handler now in place.
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for sig in dict.fromkeys(noted):
            signal.raise_signal(sig)
