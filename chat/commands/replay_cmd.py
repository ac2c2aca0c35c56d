"""`curiobot replay FILE...`: run scripted transcripts (docs/transcripts.md).

Exit 0 when all pass, 1 on any mismatch, 2 when a transcript is malformed.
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
    from curiobot.chat.replay import replay_file
    from curiobot.chat.transcript import TranscriptError

    failed = malformed = 0
    for name in args.files:
        try:
            result = replay_file(name)
        except TranscriptError as exc:
            malformed += 1
            print(f"curiobot: error: {exc}", file=sys.stderr)
            continue
        if result.ok:
            print(f"PASS {name}")
        else:
            failed += 1
            print(f"FAIL {name}")
            print(result.report)
    total = len(args.files)
    print(f"{total - failed - malformed} passed, {failed} failed, {malformed} malformed")
    if malformed:
        return 2
    return 1 if failed else 0
