"""Replies to the robot's checks (check_replies.tsv, written blind by someone who had not
read the code): each row's verdict, yes, no or unclear, and the label it names.

The table is tuned on: rows that fail stay in the file as strict xfails with a reason.
"""

from __future__ import annotations

from functools import cache

import pytest
from check_table import CheckRow, check_of, grade, read_checks

from curiobot.chat import repair
from curiobot.nlu import Parser, load_parser

ROWS = read_checks()


@cache
def _parser() -> Parser:
    return load_parser()


@pytest.mark.parametrize(
    "row",
    [
        pytest.param(
            row,
            id=row.source,
            marks=[pytest.mark.xfail(strict=True, reason=row.xfail)] if row.xfail else [],
        )
        for row in ROWS
    ],
)
def test_check_reply_row(row: CheckRow) -> None:
    problems = grade(_parser(), row)
    assert not problems, f"{row.check!r} <- {row.reply!r}: {problems}"


def test_the_table_covers_every_check_and_verdict() -> None:
    assert len(ROWS) >= 220
    kinds = {row.kind for row in ROWS}
    assert kinds == {repair.HEDGE, repair.CONFLICT, repair.CORRECTION, repair.NEW_WORD,
                     repair.CHOICE}  # fmt: skip
    assert {row.verdict for row in ROWS} == {"yes", "no", "unclear"}
    assert sum(row.xfail is not None for row in ROWS) <= len(ROWS) // 50


def test_the_check_is_rebuilt_from_its_text() -> None:
    """The table's checks are the robot's own wordings: rebuilt, each says the same text."""
    for row in ROWS:
        assert check_of(_parser(), row.kind, row.check).text == row.check, row.source
