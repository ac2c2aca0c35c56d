"""Readings of context: how the words of a question pick out objects, chosen by name.

A reading decides which candidate questions exist and how many objects each
matches (x); the measures, the strategies and the lower bound are the same
for every reading.

- `paper` (`core.readings.paper`): the paper's semantics (Sec. 3.1). Regions
  are the cells of a 3 x 3 grid; relations hold between Delaunay neighbours,
  within 67.5 degrees of an axis. It reproduces the paper and is batch mode's
  default.
- `human` (`core.readings.human`): only questions that every reasonable reader
  resolves to the same object, with strict readings for the target and a
  family of lenient ones for every other object, definite landmarks, and
  phrases beyond the paper (extremes, ordinals, diagonals, "closest to",
  "between"). It is the chat's default.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Protocol

import numpy as np

from curiobot.core.errors import KnowledgeError

if TYPE_CHECKING:
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.core.queries import Query


class CandidateSource(Protocol):
    """What the engine needs of a reading's candidate index.

    Rows are contexts; a candidate is a (row, type code) pair, type 0 the
    object question and i + 1 the question about feature i. The columns
    (`targets`, `x`, `levels`, `gammas`, `kinds`) are indexed by row.
    """

    def sync(self) -> bool: ...
    def candidate_rows(self, target: int | None = None) -> tuple[np.ndarray, np.ndarray]: ...
    def mark_failed(self, row: int, type_code: int) -> None: ...
    def query(self, row: int, type_code: int) -> Query: ...
    def indescribable(self) -> tuple[int, ...]: ...

    @property
    def targets(self) -> np.ndarray: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def levels(self) -> np.ndarray: ...
    @property
    def gammas(self) -> np.ndarray: ...
    @property
    def kinds(self) -> np.ndarray: ...


IndexFactory = Callable[..., CandidateSource]

#: The readings by name; the first is the default of the engine and of batch mode.
READINGS: tuple[str, ...] = ("paper", "human")


def _factories() -> Mapping[str, IndexFactory]:
    from curiobot.core.readings.human import HumanIndex
    from curiobot.core.readings.paper import CandidateIndex

    return {"paper": CandidateIndex, "human": HumanIndex}


def check_reading(name: str) -> str:
    """The name itself, or a KnowledgeError that lists the readings."""
    if name not in READINGS:
        raise KnowledgeError(f"unknown reading {name!r} (known: {', '.join(READINGS)})")
    return name


def candidate_index(
    name: str, kb: KnowledgeBase, *, max_level: int = 3, use_global: bool = True
) -> CandidateSource:
    """The candidate index of a reading over a knowledge base."""
    return _factories()[check_reading(name)](kb, max_level=max_level, use_global=use_global)
