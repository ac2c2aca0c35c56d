"""A few tries of the kill bench (bench/kill_saves.py): signals during --kb saves.

Each try signals a real chat (SIGINT, SIGTERM, SIGKILL in turn) the moment
the save of one of its first answers has its temp file on disk: an event,
not a delay, so that every try strikes inside a save. No acknowledged label
may be missing, no file corrupt, and no "saved" said of a file that lacks a
label. `python bench/kill_saves.py` runs 200 tries.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from _reliability_support import shared_zygote

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

pytestmark = pytest.mark.slow


def test_signals_during_saves_lose_no_acknowledged_label() -> None:
    from kill_saves import run

    figures = run(tries=6, models=1500, seed=1, modes=("write",), zygote=shared_zygote())
    assert figures.failures == []
    assert figures.tries == 6 and figures.acknowledged > 0
    assert figures.struck_in_write >= 4  # most tries struck while the save was writing
