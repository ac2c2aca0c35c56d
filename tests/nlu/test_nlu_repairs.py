"""repairs.tsv: hard replies, written before the parser handled them and never tuned on.

Negation inside any cue, echoes of the question and relational phrases,
careful open vocabulary, reworded cues, everyday shape names, typos, answers
given with a clarification, yes/no confirmations. Rows that fail stay in the
file as strict xfails with a reason.
"""

from __future__ import annotations

import pytest
from nlu_table import RepairRow, read_repairs, repair_mismatches

from curiobot.nlu import Parser

ROWS = read_repairs()


def _params(rows: list[RepairRow]) -> list[object]:
    return [
        pytest.param(
            row,
            id=row.source,
            marks=[pytest.mark.xfail(strict=True, reason=row.xfail)] if row.xfail else [],
        )
        for row in rows
    ]


@pytest.mark.parametrize("row", _params(ROWS))
def test_repair_row(parser: Parser, row: RepairRow) -> None:
    got = parser.parse(row.reply, row.expect, question=row.question).to_json()
    problems = repair_mismatches(row, got)
    assert not problems, f"{row.reply!r} ({row.expect}, {row.question!r}): {problems}"


def test_table_is_large_and_covers_its_kinds() -> None:
    assert len(ROWS) >= 150
    assert sum(r.negated is not None for r in ROWS) >= 25
    assert sum(r.question is not None for r in ROWS) >= 25
    assert sum(bool(r.unconfirmed) for r in ROWS) >= 5
    assert sum(bool(r.choices) for r in ROWS) >= 3
    assert {r.polarity for r in ROWS} >= {"yes", "no"}
    assert {r.intent for r in ROWS} >= {"answer", "deny", "dont_know", "clarify", "help", "none"}
    assert sum(r.xfail is not None for r in ROWS) <= len(ROWS) // 50  # at least 98% pass
