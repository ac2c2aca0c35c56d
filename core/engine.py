"""The engine: one conversation's loop of asking, telling and failing (SPEC section 2).

`ask` poses the next question: it brings the candidate index up to the
knowledge base, scores the candidates with the strategy, and applies the
tie-break chain. `tell` applies the human's answer to the pending question's
target; `fail` records a question that got no answer ("ambiguous",
"dont_know", "skipped", ...). The conversation rules:

- every question `ask` returns counts as posed, re-asks included;
- a failed question leaves the candidate set until the knowledge changes
  (an answer that teaches nothing new also keeps its question out);
- a run ends when it is complete, when no candidate is left, or after 10 * m
  questions posed (`stop_reason`).

Re-asking after "which one?" is the chat's policy: `ask(target=...)` picks,
among that object's remaining candidates, the one with the fewest matches.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from curiobot.core.answer import Answer
from curiobot.core.errors import KnowledgeError
from curiobot.core.knowledge import KnowledgeBase, Update
from curiobot.core.measures import beta_table, gain_table
from curiobot.core.queries import MAX_LEVEL, Query
from curiobot.core.readings import candidate_index
from curiobot.core.strategies import (
    Candidates,
    Scored,
    Selection,
    Strategy,
    check_scores,
    choose,
    get_strategy,
    top_indices,
    turn_seed,
)

__all__ = ["Engine", "Selection", "Update"]

#: The row of a pointed question (Engine.point): no row of the candidate index.
_POINTED = -1
#: A run stops after this many questions per object (SPEC section 2).
QUESTIONS_PER_OBJECT = 10


@dataclass(frozen=True, slots=True)
class _Pending:
    selection: Selection
    row: int
    type_code: int


class _Lazy:
    """The gain table, computed only if a strategy asks for it."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self._kb = kb
        self._table: np.ndarray | None = None

    def __getitem__(self, flat: np.ndarray) -> np.ndarray:
        if self._table is None:
            self._table = gain_table(self._kb).ravel()
        return self._table[flat]


class Engine:
    """Asks questions about a knowledge base's scene until it knows every label."""

    def __init__(
        self,
        kb: KnowledgeBase,
        strategy: str | Strategy = "proposed",
        *,
        seed: int = 0,
        max_level: int = MAX_LEVEL,
        use_global: bool = True,
        top: int = 5,
        reading: str = "paper",
    ) -> None:
        if isinstance(strategy, str):
            self._strategy = get_strategy(strategy)
            self._strategy_name = strategy
        elif callable(strategy):
            self._strategy = strategy
            self._strategy_name = getattr(strategy, "__name__", "custom")
        else:
            raise KnowledgeError(f"a strategy must be a name or a function, got {strategy!r}")
        if top < 1:
            raise KnowledgeError(f"top must be at least 1, got {top}")
        self._kb = kb
        self._seed = int(seed)
        self._top = top
        self._index = candidate_index(reading, kb, max_level=max_level, use_global=use_global)
        self._reading = reading
        self._questions = 0
        self._outcomes: Counter[str] = Counter()
        self._pending: _Pending | None = None
        self._stop: str | None = None
        self._tables: tuple[int, np.ndarray, _Lazy] | None = None

    # --- state ----------------------------------------------------------------

    @property
    def kb(self) -> KnowledgeBase:
        return self._kb

    @property
    def strategy_name(self) -> str:
        return self._strategy_name

    @property
    def reading(self) -> str:
        """The reading of context that decides the candidates ("paper" or "human")."""
        return self._reading

    def indescribable(self) -> tuple[int, ...]:
        """Ids of the unlabeled objects that no clear question (x = 1) can name now."""
        return self._index.indescribable()

    @property
    def questions(self) -> int:
        """Questions posed so far, failed ones and re-asks included."""
        return self._questions

    @property
    def max_questions(self) -> int:
        return QUESTIONS_PER_OBJECT * self._kb.m

    @property
    def failed(self) -> int:
        """Questions marked failed with `fail`."""
        return sum(self._outcomes.values())

    @property
    def outcomes(self) -> Mapping[str, int]:
        """Failed questions by outcome ("ambiguous", "dont_know", ...)."""
        return MappingProxyType(dict(self._outcomes))

    @property
    def pending(self) -> Selection | None:
        return None if self._pending is None else self._pending.selection

    @property
    def stop_reason(self) -> str | None:
        """The end of the run: "complete", "no_candidates", "max_questions", or None."""
        return self._stop

    @property
    def done(self) -> bool:
        return self._stop is not None

    # --- the loop -------------------------------------------------------------

    def _measure_tables(self) -> tuple[np.ndarray, _Lazy]:
        version = self._kb.version
        if self._tables is None or self._tables[0] != version:
            self._tables = (version, beta_table(self._kb), _Lazy(self._kb))
        return self._tables[1], self._tables[2]

    def ask(self, *, target: int | None = None, avoid: Sequence[int] = ()) -> Selection | None:
        """Pose the next question, or return None when the run has ended.

        With `target` (an object id), re-ask about that object: among its
        remaining candidates, the one with the fewest matches (then the
        strategy's chain). None then means that object has no candidate left,
        and does not end the run. With `avoid` (object ids), prefer questions
        about any other object (the chat's /skip: "another one, please"); those
        objects are asked about only when no other is left. A question still
        pending is marked "skipped".
        """
        if self._pending is not None:
            self.fail("skipped")
        t_index = None if target is None else self._kb.index_of(target)
        if self._kb.complete:
            self._stop = "complete"
            return None
        if self._questions >= self.max_questions:
            self._stop = "max_questions"
            return None
        rows, types = self._index.candidate_rows(target=t_index)
        if len(rows) == 0:
            if target is None:
                self._stop = "no_candidates"
            return None
        self._stop = None
        if avoid and target is None:
            avoided = [self._kb.index_of(a) for a in avoid]
            others = np.flatnonzero(~np.isin(self._index.targets[rows], avoided))
            if len(others):
                rows, types = rows[others], types[others]
        if target is not None:
            # Fewest matches first: the chat re-asks after "which one?".
            x = self._index.x[rows]
            keep = np.flatnonzero(x == x.min())
            rows, types = rows[keep], types[keep]
        return self._pose(rows, types)

    def _pose(self, rows: np.ndarray, types: np.ndarray) -> Selection:
        """Choose among candidate rows by the strategy and its tie-break chain, and pose it."""
        cand = self._candidates(rows, types)
        scores = check_scores(self._strategy(cand, self._kb), len(cand), self._strategy_name)
        chosen = choose(scores, cand.alpha, cand.seed)
        picks = top_indices(scores, cand.alpha, chosen, self._top)
        ranking = tuple(self._scored(cand, scores, rows, types, i) for i in picks)
        selection = Selection.of(
            ranking[0], strategy=self._strategy_name, candidates=len(cand), ranking=ranking
        )
        self._questions += 1
        self._pending = _Pending(selection, int(rows[chosen]), int(types[chosen]))
        return selection

    def point(self, query: Query) -> Selection | None:
        """Pose a question the human is shown rather than told: the chat marks
        `query.target` in the picture and asks about "the object I marked".

        It is no candidate of the index (no context can name the object
        clearly), so it has no scores beyond x = 1; it counts as a question
        posed, and failing it bars no candidate. None when the run is over
        (complete, or out of questions).
        """
        if self._pending is not None:
            self.fail("skipped")
        if self._kb.complete:
            self._stop = "complete"
            return None
        if self._questions >= self.max_questions:
            self._stop = "max_questions"
            return None
        self._kb.index_of(query.target)  # an unknown id raises here, not at tell
        scored = Scored(
            query=query, beta=0.0, beta_exact=0, gamma=0.5, alpha=query.level, delta=0.0,
            x=1, score=0.0,
        )  # fmt: skip
        selection = Selection.of(scored, strategy="point", candidates=1, ranking=(scored,))
        self._stop = None
        self._questions += 1
        self._pending = _Pending(selection, _POINTED, _POINTED)
        return selection

    def _candidates(self, rows: np.ndarray, types: np.ndarray) -> Candidates:
        betas, gains = self._measure_tables()
        idx = self._index
        targets = idx.targets[rows]
        width = self._kb.n + 1
        flat = targets.astype(np.int64) * width + types
        return Candidates(
            type=types,
            target=targets,
            x=idx.x[rows],
            alpha=idx.levels[rows],
            beta=betas.ravel()[flat],
            gamma=idx.gammas[rows],
            seed=turn_seed(self._seed, self._strategy_name, self._questions),
            m=self._kb.m,
            n=self._kb.n,
            gain_source=lambda: gains[flat],
            kind_source=lambda: idx.kinds[rows],
        )

    def _scored(
        self,
        cand: Candidates,
        scores: np.ndarray,
        rows: np.ndarray,
        types: np.ndarray,
        i: int,
    ) -> Scored:
        query = self._index.query(int(rows[i]), int(types[i]))
        exact = int(cand.beta[i])
        beta = exact / cand.denominator if cand.denominator else 0.0
        g = float(cand.gamma[i])
        return Scored(
            query=query,
            beta=beta,
            beta_exact=exact,
            gamma=g,
            alpha=int(cand.alpha[i]),
            delta=beta * g,
            x=int(cand.x[i]),
            score=float(scores[i]),
        )

    def tell(self, answer: Answer, *, target: int | None = None) -> Update:
        """Apply an answer to the pending question's target (or to `target`, an object id).

        An answer that teaches nothing new keeps the pending question out of
        the candidate set, as a failed question does, until knowledge changes.
        """
        if not isinstance(answer, Answer):
            raise KnowledgeError(f"tell needs an Answer, got {type(answer).__name__}")
        pending = self._pending
        if target is None:
            if pending is None:
                raise KnowledgeError("no question is pending")
            target = pending.selection.query.target
        update = self._kb.apply(target, answer)
        # An answer about another object (a correction) leaves the pending question.
        if pending is not None and pending.selection.query.target == target:
            if not update.changed and pending.row != _POINTED:
                self._index.mark_failed(pending.row, pending.type_code)
            self._pending = None
        return update

    def repeat(self, *, if_still_asked: bool = False) -> Selection | None:
        """Pose the pending question once more, as it was: the reply it had was taken
        back. It counts as a question posed. None, with the question failed, when the
        run is out of questions.

        With `if_still_asked`, the knowledge has changed since it was asked (the
        reply corrected another object): it is posed again, scored anew, only if
        the same words are still a candidate about the same object; else None,
        and the question stays pending.
        """
        pending = self._pending
        if pending is None:
            raise KnowledgeError("no question is pending")
        if self._questions >= self.max_questions:
            self.fail("retracted")
            self._stop = "max_questions"
            return None
        if not if_still_asked or pending.row == _POINTED:
            self._questions += 1
            return pending.selection
        query = pending.selection.query
        rows, types = self._index.candidate_rows(target=self._kb.index_of(query.target))
        same = [
            k
            for k in range(len(rows))
            if int(types[k]) == pending.type_code
            and self._index.query(int(rows[k]), int(types[k])).text == query.text
        ]
        if not same:
            return None
        self._pending = None
        return self._pose(rows[same[:1]], types[same[:1]])

    def withdraw(self) -> None:
        """Let go of the pending question without failing it: its reply changed what the
        robot knows of other objects, so its words may no longer fit, but nothing says
        the object cannot be asked about (a failed question would bar it)."""
        if self._pending is None:
            raise KnowledgeError("no question is pending")
        self._pending = None

    def fail(self, outcome: str) -> None:
        """Mark the pending question failed with an outcome such as "ambiguous"."""
        if self._pending is None:
            raise KnowledgeError("no question is pending")
        if self._pending.row != _POINTED:
            self._index.mark_failed(self._pending.row, self._pending.type_code)
        self._outcomes[str(outcome)] += 1
        self._pending = None

    @property
    def can_undo(self) -> bool:
        return self._kb.can_undo

    def undo(self) -> bool:
        """Undo the last knowledge update (a pending question is dropped)."""
        self._pending = None
        return self._kb.undo()

    def forget(self, label: str) -> int:
        """Forget a label everywhere (a pending question is dropped); see KnowledgeBase.forget."""
        count = self._kb.forget(label)
        self._pending = None
        return count
