"""Reads tests/chat/data/check_replies.tsv: replies to the robot's checks and what each says.

Each row holds one of the robot's checks as it asks it ("You don't sound sure:
is it a red octagon?", "Do you mean a square or a parallelogram?"), a reply,
and the verdict a careful reader gives it: yes, no or unclear, the label it
names (a choice's option, or what a "no" says it is instead) and whether it
asserts a label besides. `check_of` rebuilds the robot's `Check` from its
text; `grade` compares chat.repair.verdict's reading with the row.

Run as a script to print the rows that fail: `python tests/chat/check_table.py`.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from curiobot.chat import repair
from curiobot.nlu import Parse, Parser

TABLE = Path(__file__).parent / "data" / "check_replies.tsv"
COLUMNS = ("kind", "check", "reply", "verdict", "label", "answer")

_ARTICLE = r"(?:an? )?"
_HEDGE = re.compile(rf"^You don't sound sure: is it {_ARTICLE}(.+)\?$")
_CONFLICT = re.compile(
    rf"^Earlier I learned that this (color|shape) is {_ARTICLE}(.+)\. Is it {_ARTICLE}(.+)\?$"
)
_CORRECTION = re.compile(
    rf"^Do you mean that the (.+) I asked about before is {_ARTICLE}(\w+)"
    rf"(?:, not {_ARTICLE}(\w+))?\?$"
)
_NEW_WORD = re.compile(r"^Is '(.+)' the name of this (color|shape)\?$")
_CHOICE = re.compile(r"^Do you mean (.+)\?$")


@dataclass(frozen=True)
class CheckRow:
    source: str
    kind: str
    check: str
    reply: str
    verdict: str
    label: str | None
    answer: bool
    xfail: str | None = None


def read_checks(path: Path = TABLE) -> list[CheckRow]:
    rows: list[CheckRow] = []
    header = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split("\t")
        where = f"{path.name}:{number}"
        if not header:
            if tuple(cells) != COLUMNS:
                raise ValueError(f"{where}: header must be {' '.join(COLUMNS)}")
            header = True
            continue
        if len(cells) not in (len(COLUMNS), len(COLUMNS) + 1):
            raise ValueError(f"{where}: expected {len(COLUMNS)} cells (+ xfail)")
        kind, check, reply, verdict, label, answer = cells[: len(COLUMNS)]
        if reply.startswith('"'):
            reply = json.loads(reply)
        rows.append(
            CheckRow(
                source=where,
                kind=kind,
                check=check,
                reply=reply,
                verdict=verdict,
                label=None if label == "-" else label,
                answer=answer == "yes",
                xfail=cells[len(COLUMNS)] if len(cells) > len(COLUMNS) else None,
            )
        )
    return rows


def _feature(parser: Parser, label: str) -> str:
    return "color" if parser.lexicon.is_color(label) else "shape"


def check_of(parser: Parser, kind: str, text: str) -> repair.Check:
    """The robot's check that asks `text` (one of chat/data/phrases.toml's wordings)."""
    if kind == repair.HEDGE and (m := _HEDGE.match(text)):
        labels = tuple(m.group(1).split())
        feature = "object" if len(labels) > 1 else _feature(parser, labels[0])
        if feature == "shape":
            feature = "object"  # a shape alone is asked as the thing ("is it a star?")
        return repair.Check(repair.HEDGE, feature, labels=labels)
    if kind == repair.CONFLICT and (m := _CONFLICT.match(text)):
        feature, known, given = m.groups()
        return repair.Check(repair.CONFLICT, feature, given, known, instance=0)
    if kind == repair.CORRECTION and (m := _CORRECTION.match(text)):
        name, given, known = m.groups()
        feature = _feature(parser, given)
        label = f"{name} I asked about before"
        return repair.Check(
            repair.CORRECTION, feature, given, known, instance=0, about=0, name=label
        )
    if kind == repair.NEW_WORD and (m := _NEW_WORD.match(text)):
        word, feature = m.groups()
        return repair.Check(repair.NEW_WORD, feature, word)
    if kind == repair.CHOICE and (m := _CHOICE.match(text)):
        options = [re.sub(r"^an? ", "", o) for o in re.split(r", | or ", m.group(1))]
        return repair.Check(repair.CHOICE, _feature(parser, options[0]), choices=tuple(options))
    raise ValueError(f"not a {kind} check: {text!r}")


def reading(parser: Parser, row: CheckRow) -> tuple[repair.Check, Parse, str, str | None]:
    """How the robot reads a row's reply: its check, the parse, the verdict and its label."""
    check = check_of(parser, row.kind, row.check)
    expect = "object" if check.feature == "object" else check.feature
    parse = parser.parse(row.reply, expect, question=check.text)
    said, label = repair.verdict(check, parse, row.reply)
    return check, parse, said, label


def grade(parser: Parser, row: CheckRow) -> list[str]:
    """What differs between the robot's reading of a reply and the row (empty: right)."""
    check, parse, said, label = reading(parser, row)
    problems = []
    if said != row.verdict:
        problems.append(f"verdict: want {row.verdict}, got {said}")
    got = label if label is not None else repair.named(check, parse)
    labelled = row.verdict == "no" or check.kind == repair.CHOICE
    close = got is not None and row.label is not None and row.label in got.split()
    if row.label is not None and labelled and got != row.label and not close:
        problems.append(f"label: want {row.label}, got {got}")
    return problems


def main() -> int:
    from curiobot.nlu import load_parser

    parser = load_parser()
    rows = read_checks()
    bad = 0
    for row in rows:
        problems = grade(parser, row)
        if problems:
            bad += 1
            print(f"{row.source}: {row.check!r} <- {row.reply!r}: {problems}")
    right = len(rows) - bad
    print(f"{TABLE.name}: {right}/{len(rows)} right ({100 * right / len(rows):.1f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
