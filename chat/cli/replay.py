"""`curiobot replay FILE...`: run scripted transcripts (docs/transcripts.md).

Exit 0 when all pass, 1 on any mismatch, 2 when a transcript is malformed or
cannot be run. One bad file never stops the others: each is reported, and a
summary line ends the output. A transcript is untrusted input, so everything
printed from it is made terminal-safe first. `--junit-xml FILE` also writes the
outcomes as JUnit XML (chat.junit), one test case per transcript.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "replay",
        help="replay scripted transcripts as tests",
        description="Replay transcripts through the chat's conversation loop and check them.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="transcript files (.txt)")
    p.add_argument(
        "--junit-xml", type=Path, default=None, metavar="FILE",
        help="also write the outcomes as JUnit XML, one test case per transcript",
    )  # fmt: skip
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.replay import replay_file
    from curiobot.chat.sanitize import one_line, terminal_safe
    from curiobot.chat.transcript import TranscriptError
    from curiobot.core.errors import KnowledgeError
    from curiobot.scenes.model import SceneError

    # What a bad transcript can raise; each ends that file only.
    bad_file = (TranscriptError, UsageError, SceneError, KnowledgeError, OSError, RecursionError)
    from curiobot.chat.junit import Case, write_junit

    if args.junit_xml is not None:
        from curiobot.chat.safeio import FileUse, check_distinct, check_output_path

        check_output_path(args.junit_xml, "--junit-xml", make_parents=True)
        check_distinct([*(FileUse("FILE", Path(f), False) for f in args.files),
                        FileUse("--junit-xml", args.junit_xml, True)])  # fmt: skip
    failed = malformed = 0
    cases: list[Case] = []
    for name in args.files:
        shown = terminal_safe(name)
        started = time.perf_counter()
        try:
            result = replay_file(name)
        except bad_file as exc:
            malformed += 1
            print(f"curiobot: error: {one_line(exc)}", file=sys.stderr)
            print(f"ERROR {shown}")
            cases.append(Case(Path(name).stem, name, time.perf_counter() - started,
                              error=one_line(exc)))  # fmt: skip
            continue
        seconds = time.perf_counter() - started
        if result.ok:
            print(f"PASS {shown}")
            cases.append(Case(Path(name).stem, name, seconds))
        else:
            failed += 1
            print(f"FAIL {shown}")
            for line in result.report.splitlines():
                print(terminal_safe(line))
            cases.append(Case(Path(name).stem, name, seconds, failure=result.report))
        sys.stdout.flush()
    if args.junit_xml is not None:
        from curiobot.chat.safeio import make_parent, reason

        make_parent(args.junit_xml, "--junit-xml")
        try:
            write_junit(args.junit_xml, cases)
        except OSError as exc:
            raise UsageError(f"cannot write --junit-xml {args.junit_xml}: {reason(exc)}") from None
    total = len(args.files)
    print(f"{total - failed - malformed} passed, {failed} failed, {malformed} malformed")
    if malformed:
        return 2
    return 1 if failed else 0
