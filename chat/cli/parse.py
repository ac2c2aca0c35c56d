"""`curiobot parse TEXT [--expect object|color|shape] [--question Q]`: how a reply is understood.

`--question` gives the robot's question, so that labels the reply only
repeats from it are not taken for answers (and, without --expect, the type
it asks sets the expectation). With TEXT "-", replies are read from stdin,
one per line, and one JSON line
is printed for every input line, empty ones included, with the pipeline
loaded once. Bytes that are not UTF-8 are replaced, never fatal. A line longer
than the parser accepts is not parsed: its JSON says "too_long": true and
stderr says which line it was; stdin is read in bounded pieces, so even a
line of a gigabyte costs no more memory than the limit.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from typing import IO

_CHUNK = 1 << 16


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "parse",
        help="show how a reply is understood",
        description=(
            "Parse a reply as the chat would and print it as JSON (intent, color, shape, "
            'object and flags). TEXT "-" reads one reply per line from stdin.'
        ),
    )
    p.add_argument("text", metavar="TEXT", help='the reply, or "-" for one reply per stdin line')
    p.add_argument(
        "--expect",
        metavar="KIND",
        default=None,
        help="what the question asked for: object, or a feature such as color, shape or size "
        "(default: the --question's type, else nothing)",
    )
    p.add_argument(
        "--question",
        metavar="Q",
        default=None,
        help='the question the reply answers ("What is the color of the object below the cross?")',
    )
    p.set_defaults(run=run)


def read_lines(stream: IO[bytes], limit: int) -> Iterator[tuple[str, bool]]:
    """(line, too_long) for every line of a byte stream, decoded leniently.

    A line of more than `limit` bytes is skipped to its end in chunks and
    yielded as ("", True), so memory stays bounded whatever the input.
    """
    while True:
        raw = stream.readline(limit + 1)
        if not raw:
            return
        if len(raw) > limit and not raw.endswith(b"\n"):
            while True:
                rest = stream.readline(_CHUNK)
                if not rest or rest.endswith(b"\n"):
                    break
            yield "", True
            continue
        yield raw.decode("utf-8", errors="replace").rstrip("\r\n"), False


def _emit(parse_json: dict[str, object]) -> None:
    sys.stdout.write(json.dumps(parse_json) + "\n")
    sys.stdout.flush()


def run(args: argparse.Namespace) -> int:
    from curiobot.nlu import MAX_REPLY_CHARS, Parse, load_parser

    parser = load_parser()
    if args.expect is not None and args.expect not in parser.expects:
        # Checked here, not by argparse: the features are the lexicon's, read with the parser.
        from curiobot.chat.errors import UsageError

        kinds = ", ".join(parser.expects)
        raise UsageError(f"--expect must be one of {kinds}, not {args.expect!r}")
    refused = Parse(intent="none", too_long=True).to_json()
    if args.text != "-":
        result = parser.parse(args.text, args.expect, question=args.question)
        if result.too_long:
            _warn(f"reply of {len(args.text)} characters is over {MAX_REPLY_CHARS}; not parsed")
        _emit(result.to_json())
        return 0
    # UTF-8 needs at most 4 bytes a character; the parser checks the exact length.
    for number, (line, too_long) in enumerate(read_lines(sys.stdin.buffer, 4 * MAX_REPLY_CHARS), 1):
        result_json = (
            refused
            if too_long
            else parser.parse(line, args.expect, question=args.question).to_json()
        )
        if result_json["too_long"]:
            _warn(f"line {number}: reply is over {MAX_REPLY_CHARS} characters; not parsed")
        _emit(result_json)
    return 0


def _warn(message: str) -> None:
    print(f"curiobot: warning: {message}", file=sys.stderr)
