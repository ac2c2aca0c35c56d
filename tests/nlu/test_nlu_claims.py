"""Replies read as claims about referents: the development tables, row by row, and the
held-out table's score.

claims_tuning.tsv to claims_tuning4.tsv were written blind
(by people who had not read nlu/) and are tuned on: every row is a test, and
rows that fail stay in the file as strict xfails with a reason.
claims_heldout.tsv was written blind too and is never tuned on: only its score
is tested, against a floor, so that a change cannot quietly make it worse.
"""

from __future__ import annotations

import pytest
from claims_table import ClaimRow, asserted_elsewhere, grade, read_claims

from curiobot.nlu import Parser

TUNING = [row for name in ("claims_tuning.tsv", "claims_tuning2.tsv", "claims_tuning3.tsv",
                           "claims_tuning4.tsv")
          for row in read_claims(name)]  # fmt: skip
HELDOUT = read_claims("claims_heldout.tsv")

#: The held-out table's score as last measured (first 242 of 262 rows right and 10
#: teaching the target a label the reply did not assert of it; after tuning on three
#: more blind tables, 252 and 0). A floor against regressions; the goal is 98% and none.
HELDOUT_RIGHT = 252
HELDOUT_LEAKS = 0


def _vocabulary(parser: Parser) -> frozenset[str]:
    return frozenset(parser.lexicon.colors | parser.lexicon.shapes)


def _params(rows: list[ClaimRow]) -> list[object]:
    return [
        pytest.param(
            row,
            id=row.source,
            marks=[pytest.mark.xfail(strict=True, reason=row.xfail)] if row.xfail else [],
        )
        for row in rows
    ]


@pytest.mark.parametrize("row", _params(TUNING))
def test_claims_tuning_row(parser: Parser, row: ClaimRow) -> None:
    got = parser.parse(row.reply, row.expect, question=row.question).to_json()
    problems = grade(row, got, _vocabulary(parser))
    assert not problems, f"{row.reply!r} ({row.expect}, {row.question!r}): {problems}"


def test_the_tuning_table_covers_every_kind() -> None:
    refs = {ref for row in TUNING for ref, _ in row.others}
    assert refs == {"previous", "landmark", "other"}
    assert sum(row.intent == "none" for row in TUNING) >= 20  # chit-chat
    assert sum("hedged" in row.checks for row in TUNING) >= 20
    assert sum(any(c.startswith("choice:") for c in row.checks) for row in TUNING) >= 5
    assert sum(row.xfail is not None for row in TUNING) <= len(TUNING) // 20  # 95% pass


def test_the_heldout_table_does_not_get_worse(parser: Parser) -> None:
    assert len(HELDOUT) >= 200
    vocabulary = _vocabulary(parser)
    right = leaks = 0
    for row in HELDOUT:
        got = parser.parse(row.reply, row.expect, question=row.question).to_json()
        right += not grade(row, got, vocabulary)
        leaks += asserted_elsewhere(row, got, vocabulary)
    assert right >= HELDOUT_RIGHT, f"{right} of {len(HELDOUT)} right"
    assert leaks <= HELDOUT_LEAKS, f"{leaks} rows teach the target a label not asserted of it"
