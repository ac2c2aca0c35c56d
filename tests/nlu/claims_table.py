"""Reads the claims tables (claims_tuning.tsv, claims_heldout.tsv) and grades a parse on a row.

A row says what a reply asserts about the question's target, what it says of
other referents (the previous object, a landmark, another object it
describes), and what the robot must ask before learning (a hedge to
confirm, a choice, a new word). `grade` compares one parse with one row;
`asserted_elsewhere` tells whether the parse would teach the target a label
the reply did not assert about it, the error that matters most.

Run as a script to print the rows of a table that fail:
`python tests/nlu/claims_table.py claims_tuning.tsv`.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).parent
COLUMNS = ("expect", "question", "reply", "intent", "target", "others", "checks")
REFERENTS = ("previous", "landmark", "other")

Pairs = frozenset[tuple[str, str]]

#: Words that end the head of a question ("the leftmost circle" of "... circle in the ...").
_HEAD_END = re.compile(r"\s(?:in|at|to|above|below|closest|between|next|on|right|left)\b|\?$")
_QUESTION = re.compile(r"^What is the (?:label|color|shape|size) of the (.*)$")


@dataclass(frozen=True)
class ClaimRow:
    source: str
    expect: str | None
    question: str | None
    reply: str
    intent: str
    target: Pairs
    others: frozenset[tuple[str, Pairs]]
    checks: frozenset[str]
    xfail: str | None = None  # reason, for a known failure (an 8th cell)


def _pairs(cell: str, where: str) -> Pairs:
    if cell == "-":
        return frozenset()
    out = set()
    for part in cell.split(","):
        kind, sep, label = part.partition("=")
        if not sep or not kind or not label:
            raise ValueError(f"{where}: bad label {part!r}")
        out.add((kind.strip(), label.strip()))
    return frozenset(out)


def read_claims(name: str) -> list[ClaimRow]:
    path = HERE / name
    rows: list[ClaimRow] = []
    header = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split("\t")
        where = f"{name}:{number}"
        if not header:
            if tuple(cells) != COLUMNS:
                raise ValueError(f"{where}: header must be {' '.join(COLUMNS)}")
            header = True
            continue
        if len(cells) not in (len(COLUMNS), len(COLUMNS) + 1):
            raise ValueError(f"{where}: expected {len(COLUMNS)} cells (+ xfail), got {len(cells)}")
        expect, question, reply, intent, target, others, checks = cells[: len(COLUMNS)]
        if reply.startswith('"'):
            reply = json.loads(reply)
        other_set = set()
        if others != "-":
            for part in others.split(";"):
                ref, sep, labels = part.partition(":")
                if not sep or ref not in REFERENTS:
                    raise ValueError(f"{where}: bad claim {part!r}")
                other_set.add((ref, _pairs(labels, where)))
        rows.append(
            ClaimRow(
                source=where,
                expect=None if expect == "-" else expect,
                question=None if question == "-" else question,
                reply=reply,
                intent=intent,
                target=_pairs(target, where),
                others=frozenset(other_set),
                checks=frozenset() if checks == "-" else frozenset(checks.split(";")),
                xfail=cells[len(COLUMNS)] if len(cells) > len(COLUMNS) else None,
            )
        )
    return rows


def head_labels(question: str | None, vocabulary: frozenset[str]) -> frozenset[str]:
    """The labels a question uses for its target's own head ("circle" of "the leftmost circle")."""
    if not question:
        return frozenset()
    found = _QUESTION.match(question)
    if found is None:
        return frozenset()
    rest = found.group(1)
    end = _HEAD_END.search(" " + rest)
    head = (" " + rest)[: end.start()] if end else rest
    return frozenset(w for w in head.split() if w in vocabulary)


def _target_of(parse: dict[str, object]) -> Pairs:
    pairs = {
        (k, str(v)) for k, v in parse.items() if k in ("color", "shape", "size") and v is not None
    }
    obj = parse.get("object")
    if obj is not None and not (parse.get("color") and parse.get("shape")):
        pairs.add(("object", str(obj)))
    return frozenset(pairs)


def _checks_of(parse: dict[str, object]) -> frozenset[str]:
    out: set[str] = set()
    if parse.get("hedged"):
        out.add("hedged")
    for kind, options in dict(parse.get("choices") or {}).items():  # type: ignore[call-overload]
        if options:
            out.add(f"choice:{kind}={'|'.join(sorted(options))}")
    for kind, words in dict(parse.get("unconfirmed") or {}).items():  # type: ignore[call-overload]
        for word in words:
            out.add(f"word:{kind}={word}")
    return frozenset(out)


def _others_of(parse: dict[str, object]) -> frozenset[tuple[str, Pairs]]:
    out = set()
    for claim in parse.get("claims") or []:  # type: ignore[attr-defined]
        ref = claim["referent"]
        if ref not in REFERENTS:
            continue
        pairs = {(k, str(claim[k])) for k in ("color", "shape", "size") if claim.get(k)}
        if claim.get("object") and not (claim.get("color") and claim.get("shape")):
            pairs.add(("object", str(claim["object"])))
        if pairs:
            out.add((ref, frozenset(pairs)))
    return frozenset(out)


def grade(row: ClaimRow, parse: dict[str, object], vocabulary: frozenset[str]) -> list[str]:
    """What differs between a row and a parse's JSON, as readable lines (empty: right)."""
    head = head_labels(row.question, vocabulary)
    # A word still to be confirmed is no label learned, whether or not a row lists it.
    words = {c.split("=", 1)[1] for c in row.checks if c.startswith("word:")}
    want = frozenset(p for p in row.target if p[1] not in head and p[1] not in words)
    got = frozenset(p for p in _target_of(parse) if p[1] not in head)
    problems = []
    if parse["intent"] != row.intent:
        problems.append(f"intent: want {row.intent}, got {parse['intent']}")
    if got != want:
        problems.append(f"target: want {sorted(want)}, got {sorted(got)}")
    others = _others_of(parse)
    if others != row.others:
        problems.append(f"others: want {sorted(row.others)}, got {sorted(others)}")
    checks = _checks_of(parse)
    if checks != row.checks:
        problems.append(f"checks: want {sorted(row.checks)}, got {sorted(checks)}")
    return problems


def asserted_elsewhere(row: ClaimRow, parse: dict[str, object], vocabulary: frozenset[str]) -> bool:
    """Whether the parse gives the target a label the reply did not assert about it."""
    head = head_labels(row.question, vocabulary)
    got = {p for p in _target_of(parse) if p[1] not in head}
    want = {p for p in row.target if p[1] not in head}
    return bool(got - want)


def main(argv: list[str]) -> int:
    from curiobot.nlu import load_parser

    parser = load_parser()
    vocabulary = frozenset(parser.lexicon.colors | parser.lexicon.shapes)
    for name in argv or ["claims_tuning.tsv"]:
        rows = read_claims(name)
        bad = wrong = 0
        for row in rows:
            parse = parser.parse(row.reply, row.expect, question=row.question).to_json()
            problems = grade(row, parse, vocabulary)
            wrong += asserted_elsewhere(row, parse, vocabulary)
            if problems:
                bad += 1
                print(f"{row.source}: {row.reply!r} ({row.expect}; {row.question})")
                for p in problems:
                    print(f"    {p}")
        right = len(rows) - bad
        print(
            f"{name}: {right}/{len(rows)} right ({100 * right / len(rows):.1f}%), "
            f"{wrong} teaching the target a label not asserted about it"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
