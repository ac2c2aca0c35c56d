"""`curiobot replay FILE...`: run scripted transcripts (docs/transcripts.md).

Exit 0 when all pass, 1 on any mismatch, 2 when a transcript is malformed or
cannot be run. One bad file never stops the others: each is reported, and a
summary line ends the output. A transcript is untrusted input, so everything
printed from it is made terminal-safe first.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "replay",
        help="replay scripted transcripts as tests",
        description="Replay transcripts through the chat's conversation loop and check them.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="transcript files (.txt)")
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
    failed = malformed = 0
    for name in args.files:
        shown = terminal_safe(name)
        try:
            result = replay_file(name)
        except bad_file as exc:
            malformed += 1
            print(f"curiobot: error: {one_line(exc)}", file=sys.stderr)
            print(f"ERROR {shown}")
            continue
        if result.ok:
            print(f"PASS {shown}")
        else:
            failed += 1
            print(f"FAIL {shown}")
            for line in result.report.splitlines():
                print(terminal_safe(line))
        sys.stdout.flush()
    total = len(args.files)
    print(f"{total - failed - malformed} passed, {failed} failed, {malformed} malformed")
    if malformed:
        return 2
    return 1 if failed else 0
