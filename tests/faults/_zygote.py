"""A warm `curiobot` process that forks a fresh command on request (the fault tests' spawner).

Starting `curiobot` costs seconds (spaCy, OpenCV, numpy); the kill and
interrupt tests start it dozens of times. This process loads everything
once, then for every request forks a child that runs `curiobot.chat.cli.main`
exactly as the console script does, with its own stdin, stdout, stderr,
working folder and environment. The child is the real program, only without
the import time.

Protocol: "ready" once warm; then one JSON request per line on stdin,
{"argv", "cwd", "env", "stdin", "stdout", "stderr", "group"}; the
replies on stdout are
"started PID" at once and "exited PID STATUS" when the child ends (STATUS is
the exit code, or -N when signal N killed it). One child at a time.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys

HELD = {signal.SIGINT, signal.SIGTERM}


def _preload() -> None:
    """Import and warm everything a chat and a batch use, by running one chat here."""
    import contextlib
    import io

    import matplotlib.pyplot  # noqa: F401  (batch plots)

    from curiobot.chat import interrupts
    from curiobot.chat.batch import plots, report, runner  # noqa: F401
    from curiobot.chat.cli import main
    from curiobot.scenes.perception import canonical_shape_descriptor
    from curiobot.scenes.shapes import SHAPES

    for shape in SHAPES:
        canonical_shape_descriptor(shape)
    import tempfile

    stdin = sys.stdin
    try:
        sys.stdin = io.TextIOWrapper(io.BytesIO(b"red circle\n"))
        with contextlib.redirect_stdout(io.StringIO()), tempfile.TemporaryDirectory() as out:
            main(["chat", "--objects", "12", "--seed", "5"])
            main(["batch", "--scenes", "1", "--objects", "5", "--strategies", "proposed,random",
                  "--out", out, "--quiet"])  # fmt: skip
    finally:
        sys.stdin = stdin
    # The console script installs this first thing; a forked child has it from birth.
    interrupts.handle_sigterm()


def _child(request: dict) -> None:
    import atexit
    import tempfile

    try:
        if request.get("group"):
            os.setpgid(0, 0)
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        tempfile.tempdir = None
        for fd, key, flags in (
            (0, "stdin", os.O_RDONLY),
            (1, "stdout", os.O_WRONLY | os.O_CREAT | os.O_APPEND),
            (2, "stderr", os.O_WRONLY | os.O_CREAT | os.O_APPEND),
        ):
            opened = os.open(request[key], flags, 0o644)
            os.dup2(opened, fd)
            os.close(opened)
        from curiobot.chat.cli import main

        # Held since the fork: a signal now strikes the program, not this set-up.
        signal.pthread_sigmask(signal.SIG_UNBLOCK, HELD)
        code = main(request["argv"])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 2
    except KeyboardInterrupt as exc:
        from curiobot.chat.interrupts import exit_status

        code = exit_status(exc)
    try:
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


def main() -> None:
    _preload()
    commands = os.fdopen(0, "rb", buffering=0)
    replies = os.fdopen(os.dup(1), "w", buffering=1)
    replies.write("ready\n")
    while True:
        line = b""
        while not line.endswith(b"\n"):
            chunk = commands.read(1)
            if not chunk:
                return
            line += chunk
        request = json.loads(line)
        signal.pthread_sigmask(signal.SIG_BLOCK, HELD)
        pid = os.fork()
        if pid == 0:
            replies.close()
            _child(request)
        if request.get("group"):
            with contextlib.suppress(OSError):
                os.setpgid(pid, pid)  # here too, so the group exists before "started"
        signal.pthread_sigmask(signal.SIG_UNBLOCK, HELD)
        replies.write(f"started {pid}\n")
        while True:
            try:
                _, status = os.waitpid(pid, 0)
                break
            except KeyboardInterrupt:
                continue  # a signal meant for the child's group
            except ChildProcessError:
                status = 0
                break
        code = os.waitstatus_to_exitcode(status)
        replies.write(f"exited {pid} {code}\n")


if __name__ == "__main__":
    main()
