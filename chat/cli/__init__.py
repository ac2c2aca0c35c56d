"""The `curiobot` command: one entry point, one small module per subcommand.

Each subcommand module exposes `add_parser(subparsers)` and `run(args) -> int`
and imports its heavy libraries (spaCy, OpenCV) inside `run`, so that
`curiobot --help` and start-up stay fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

#: Subcommand modules under curiobot.chat.cli, in --help order.
SUBCOMMANDS: tuple[str, ...] = (
    "chat", "scene", "parse", "kb", "batch", "report", "replay", "study",
)  # fmt: skip


class _Parser(argparse.ArgumentParser):
    """argparse with SPEC's one-line error and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


class _Version(argparse.Action):
    """`--version`: the version is looked up only when asked for (importlib.metadata is slow)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        kwargs.update(nargs=0, default=argparse.SUPPRESS)
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> NoReturn:
        import curiobot

        print(f"curiobot {curiobot.__version__}")  # stdout, as argparse's own version action
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="curiobot",
        description="A robot that learns the names of things in a scene by asking you.",
    )
    parser.add_argument("--version", action=_Version, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in SUBCOMMANDS:
        importlib.import_module(f"curiobot.chat.cli.{module}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; known errors become one line on stderr and exit 2.

    Ctrl-C at any moment of it, while the libraries are still being imported
    too, is exit 130 (143 for SIGTERM) without a traceback.
    """
    from curiobot.chat.interrupts import exit_status  # the standard library only: quick

    try:
        return _main(argv)
    except KeyboardInterrupt as exc:
        return exit_status(exc)


def _main(argv: Sequence[str] | None) -> int:
    from curiobot.chat.errors import UsageError
    from curiobot.core.errors import KnowledgeError
    from curiobot.scenes.model import SceneError

    known: tuple[type[BaseException], ...] = (UsageError, SceneError, KnowledgeError)

    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # as typed: for provenance
    if args.command is None:
        parser.print_help()
        return 2
    from curiobot.chat.interrupts import exit_status, kept_signal_handlers
    from curiobot.chat.sanitize import one_line

    try:
        # Commands change them; a caller in-process keeps its own (argv None: the program).
        with kept_signal_handlers(program=argv is None):
            return int(args.run(args) or 0)
    except known as exc:
        # One line, whatever the message quotes from a file: no newline, no escape code.
        print(f"curiobot: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C (130) or SIGTERM (143)
        return exit_status(exc)
    except BrokenPipeError:
        _quiet_stdout()  # else the interpreter's last flush complains on stderr
        return 0


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, once its reader has gone."""
    import contextlib
    import os

    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
