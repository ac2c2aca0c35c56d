"""The reply tables: every row of tuning.tsv and heldout.tsv must parse as written.

heldout.tsv was written before the parser, heldout_late.tsv after it but
before the parser ever saw its rows; neither was tuned on. Their failures
stay in the files as strict xfails with a reason.
"""

from __future__ import annotations

import pytest
from nlu_table import FLAGS, PAPER_COLORS, PAPER_SHAPES, Row, mismatches, read_table

from curiobot.nlu import INTENTS, Parser

TUNING = read_table("tuning.tsv")
HELDOUT = read_table("heldout.tsv") + read_table("heldout_late.tsv")


def _params(rows: list[Row]) -> list[object]:
    marks = lambda row: [pytest.mark.xfail(strict=True, reason=row.xfail)] if row.xfail else []  # noqa: E731
    return [pytest.param(row, id=row.source, marks=marks(row)) for row in rows]


@pytest.mark.parametrize("row", _params(TUNING))
def test_tuning_row(parser: Parser, row: Row) -> None:
    got = parser.parse(row.reply, row.expect).to_json()
    assert not mismatches(row, got), f"{row.reply!r} ({row.expect}): {mismatches(row, got)}"


@pytest.mark.parametrize("row", _params(HELDOUT))
def test_heldout_row(parser: Parser, row: Row) -> None:
    got = parser.parse(row.reply, row.expect).to_json()
    assert not mismatches(row, got), f"{row.reply!r} ({row.expect}): {mismatches(row, got)}"


def test_tables_are_large_and_split() -> None:
    assert len(TUNING) + len(HELDOUT) >= 250
    assert len(HELDOUT) >= 100
    overlap = {(r.expect, r.reply) for r in TUNING} & {(r.expect, r.reply) for r in HELDOUT}
    assert not overlap, f"rows in both parts: {sorted(overlap, key=str)[:5]}"


@pytest.mark.parametrize("rows", [TUNING, HELDOUT], ids=["tuning", "heldout"])
def test_tables_cover_every_intent_label_and_flag(rows: list[Row]) -> None:
    intents = [r.intent for r in rows]
    for intent in INTENTS:
        assert intents.count(intent) >= 5, f"few rows of intent {intent}"
    colors = {r.color for r in rows}
    shapes = {r.shape for r in rows}
    assert set(PAPER_COLORS) <= colors, set(PAPER_COLORS) - colors
    assert set(PAPER_SHAPES) <= shapes, set(PAPER_SHAPES) - shapes
    for flag in FLAGS:
        assert sum(flag in r.flags for r in rows) >= 5, f"few rows flagged {flag}"
    assert {"object", "color", "shape", None} <= {r.expect for r in rows}
    # open vocabulary: labels outside the lexicon, as colors, shapes and objects
    assert any(r.object and not r.shape for r in rows)
