"""Confirmation by repeated evidence: how the robot ends with correct labels under noise.

With `--noise P` the simulated human gives a wrong label with probability P,
and with `--guess-ambiguous` it may answer about another object than the one
meant. One answer is then not proof. The policy (`VerifyingEngine`):

- every label learned from an answer is *provisional*; labels known at the
  start are trusted;
- a provisional label is confirmed when at least two answers name it and it
  leads every other label by two votes (two agreeing answers, or three to
  one after a disagreement). Right after
  the answer that taught it, the robot asks about it again with an
  unambiguous question (x = 1) built for that instance alone: the feature
  question "What is the color of ...?" about one of its objects (an object
  question when both of the object's labels are provisional, which checks
  both at once), phrased with a context not used before for it;
- when answers disagree, more are asked until one label is confirmed; if it
  is not the label held, the instance is relabeled. Every answer that names a
  provisional instance counts as a vote, whichever question it answered;
- a question the robot thought unambiguous (x = 1) that the human could not
  place ("I don't see that", "which one?") shows a wrong label in its
  context: each learned label it names loses a vote and is checked again;
- an instance with no unambiguous question left, or still unconfirmed after
  MAX_ASKS verification questions, takes the label most answers gave (its
  current one on a tie), and counts in `unverified`.

Every verification question is posed through the same conversation loop and
counts as a question posed (and towards the 10 x m cap). The wrapper is an
engine to the loop, in the way gymnasium's `Wrapper` is an environment: it
overrides what verification changes (ask, tell, fail, point, repeat, undo,
forget, the question count and the stop reason) and hands every other
attribute to the wrapped engine, so that nothing the loop needs is missed.

The verification question is core's (`core.verification`): a yes/no
question about the held label ("Is the color of the circle below the star
red?"), chosen on a shadow knowledge base without the labels in doubt and
scored by `core.measures.verification_score`. "Yes" is a vote for the held
label, "no, it's blue" a vote for blue, a bare "no" takes one vote from the
held label. A relabel is `KnowledgeBase.relabel`, which changes that one
instance and no other.
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from curiobot.core.answer import Answer
    from curiobot.core.engine import Engine
    from curiobot.core.knowledge import KnowledgeBase, Update
    from curiobot.core.queries import Query
    from curiobot.core.strategies import Selection

#: Votes a label needs to be confirmed (and it must lead every other label).
CONFIRMATIONS = 2
#: ... and lead the runner-up by this many votes (2: a 1-1 split needs two more agreeing).
LEAD = 2
#: Verification questions at most per instance before its label is left as it is.
MAX_ASKS = 6
#: Outcomes of a question the robot thought unambiguous that show a wrong label:
#: the human found no such object ("unusable": no reply could be used) or several.
DOUBTING = frozenset({"unusable", "ambiguous"})
#: The outcome of a bare "no" to a verification question (chat.conversation).
DENIED = "denied"

Instance = tuple[int, int]  # (feature index, instance code)


@dataclass
class _Pending:
    selection: Selection
    instances: tuple[Instance, ...]


@dataclass
class VerifyingEngine:
    """An engine that confirms every learned label by a second, agreeing answer."""

    engine: Engine
    max_level: int = 3
    votes: dict[Instance, Counter[str]] = field(default_factory=dict, init=False)
    asked: Counter[Instance] = field(default_factory=Counter, init=False)
    used: dict[Instance, set[str]] = field(default_factory=dict, init=False)
    queue: deque[Instance] = field(default_factory=deque, init=False)
    #: Verification questions posed.
    posed: int = 0
    #: Instances relabeled after their votes disagreed with the held label.
    relabeled: int = 0
    #: Instances left with an unconfirmed label (no question left, or no majority).
    unverified: int = 0
    _pending: _Pending | None = field(default=None, init=False)
    _stop: str | None = field(default=None, init=False)

    # ---- the engine interface the conversation uses

    @property
    def kb(self) -> KnowledgeBase:
        return self.engine.kb

    @property
    def questions(self) -> int:
        return self.engine.questions + self.posed

    @property
    def stop_reason(self) -> str | None:
        return self._stop or self.engine.stop_reason

    def __getattr__(self, name: str) -> Any:
        # Only called for attributes the wrapper does not have: the engine's own
        # (reading, can_undo, indescribable, strategy_name, max_questions, ...).
        if name.startswith("__") or name == "engine":
            raise AttributeError(name)
        return getattr(self.engine, name)

    def undo(self) -> bool:
        """Undo the last knowledge update; a pending verification question is dropped."""
        self._pending = None
        return self.engine.undo()

    def forget(self, label: str) -> int:
        """Forget a label everywhere; a pending verification question is dropped."""
        self._pending = None
        return self.engine.forget(label)

    def ask(self, *, target: int | None = None, avoid: Sequence[int] = ()) -> Selection | None:
        if self._pending is not None:
            self.fail("skipped")
        if self.questions >= self.engine.max_questions:
            self._stop = "max_questions"
            return None
        if target is not None or avoid:
            # A re-ask after "which one?" comes first (the loop announces it as one);
            # so does /skip's "another object, please".
            return self.engine.ask(target=target, avoid=avoid)
        while self.queue:
            inst = self.queue[0]
            if self._resolved(inst):
                self.queue.popleft()
                continue
            if self.asked[inst] >= MAX_ASKS:
                self.queue.popleft()
                self._settle(inst)
                continue
            selection = self._verification(inst)
            if selection is None:
                self.queue.popleft()
                self._settle(inst)
                continue
            self.posed += 1
            return selection
        self._stop = None
        return self.engine.ask(target=target)

    def point(self, query: Query) -> Selection | None:
        """A question about a marked object: the engine's (a pending check is dropped)."""
        if self._pending is not None:
            self.fail("skipped")
        if self.questions >= self.engine.max_questions:
            self._stop = "max_questions"
            return None
        return self.engine.point(query)

    def repeat(self, *, if_still_asked: bool = False) -> Selection | None:
        """The pending question once more: a verification question counts as posed again."""
        if self._pending is None:
            return self.engine.repeat(if_still_asked=if_still_asked)
        if self.questions >= self.engine.max_questions:
            self.fail("retracted")
            self._stop = "max_questions"
            return None
        self.posed += 1
        return self._pending.selection

    def withdraw(self) -> None:
        """Let go of the pending question, unfailed (see Engine.withdraw)."""
        if self._pending is None:
            self.engine.withdraw()
        self._pending = None

    def tell(self, answer: Answer, *, target: int | None = None) -> Update:
        """Apply an answer: to the real engine, or as a vote on a verified instance."""
        if self._pending is None:
            obj = target if target is not None else self._engine_target()
            update = self.engine.tell(answer, target=target)
            if obj is not None:
                self._count_votes(obj, answer, learned=update.learned)
            return update
        pending, self._pending = self._pending, None
        obj = pending.selection.query.target
        before = self.kb.percent
        changed = self._count_votes(obj, answer, learned=())
        from curiobot.core.knowledge import Update

        return Update(
            target=obj,
            learned=tuple(changed),
            object_label=None,
            propagated=0,
            conflicts=(),
            before=before,
            after=self.kb.percent,
        )

    def fail(self, outcome: str) -> None:
        if self._pending is None:
            selection = self.engine.pending
            self.engine.fail(outcome)
        else:
            selection = self._pending.selection
            if outcome == DENIED:
                # A bare "no" to "Is it red?": red loses a vote, and no label gains one.
                for i, k in self._pending.instances:
                    votes = self.votes.get((i, k))
                    held = self.kb.instance_label(i, k)
                    if votes is not None and held is not None:
                        votes[held] = max(0, votes[held] - 1)
            self._pending = None  # the instance stays queued and gets another question
        if selection is not None and outcome in DOUBTING and selection.query.matches == 1:
            self._doubt(selection.query)

    # ---- votes

    def _engine_target(self) -> int | None:
        pending = self.engine.pending
        return None if pending is None else pending.query.target

    def _count_votes(
        self, obj: int, answer: Answer, *, learned: tuple[tuple[str, str], ...]
    ) -> list[tuple[str, str]]:
        """Record the answer's labels as votes for the target's instances; relabel on a majority."""
        kb = self.kb
        j = kb.index_of(obj)
        fresh = {name for name, _ in learned}
        changed: list[tuple[str, str]] = []
        for i, f in enumerate(kb.features):
            given = answer.get(f.name)
            if given is None:
                continue
            inst = (i, int(kb.instances[i, j]))
            if f.name in fresh:
                self.votes[inst] = Counter({given: 1})
                self.queue.append(inst)
                continue
            if inst not in self.votes:
                continue  # trusted (initial) knowledge: nothing to confirm
            self.votes[inst][given] += 1
            winner = self._winner(inst)
            held = kb.instance_label(i, inst[1])
            if winner is not None and winner != held:
                self._relabel(inst, winner)
                self.relabeled += 1
                changed.append((f.name, winner))
        return changed

    def _winner(self, inst: Instance) -> str | None:
        ranked = self.votes[inst].most_common(2)
        top, count = ranked[0]
        second = ranked[1][1] if len(ranked) > 1 else 0
        if count < CONFIRMATIONS or count - second < LEAD:
            return None
        return top

    def _resolved(self, inst: Instance) -> bool:
        winner = self._winner(inst)
        return winner is not None and winner == self.kb.instance_label(*inst)

    def _settle(self, inst: Instance) -> None:
        """No more questions for this instance: go with the plurality, if there is one."""
        if self._resolved(inst):
            return
        self.unverified += 1
        ranked = self.votes[inst].most_common(2)
        top, count = ranked[0]
        if len(ranked) > 1 and ranked[1][1] == count:
            return  # a tie: keep the label held
        if top != self.kb.instance_label(*inst):
            self._relabel(inst, top)
            self.relabeled += 1

    def _relabel(self, inst: Instance, label: str) -> None:
        """Give one instance the label its votes now favour; others keep theirs."""
        i, k = inst
        self.kb.relabel(self.kb.features[i].name, k, label)

    # ---- verification questions

    def _verification(self, inst: Instance) -> Selection | None:
        """An unambiguous yes/no question about this instance's label, or None.

        Core phrases it (core.verification) on a shadow knowledge base that
        lacks every label still unconfirmed, so that its context rests on
        trusted or confirmed labels only; a context already used for this
        instance is not used again.
        """
        from curiobot.core.verification import verification

        kb = self.kb
        hide = {inst, *(p for p in self.votes if not self._resolved(p))}
        used = self.used.setdefault(inst, set())
        found = verification(kb, inst, hide=hide, used=used, max_level=self.max_level)
        if found is None:
            return None
        used.add(found.open_text)
        for a in found.instances:
            if a in self.votes:
                self.asked[a] += 1
        selection = _selection(kb, found.query, found.score)
        self._pending = _Pending(selection, found.instances)
        return selection

    # ---- doubt

    def _doubt(self, query: Query) -> None:
        """A question the robot thought unambiguous found no object, or several.

        Then a label it rests on is wrong: every learned label named in its
        context loses one vote and is checked again.
        """
        kb = self.kb
        names = [f.name for f in kb.features]
        pairs = list(query.context.self_items)
        for item in query.context.local:
            pairs.extend(item.neighbor)
        for name, label in pairs:
            if name not in names:
                continue  # a non-compositional object label: not voted on
            i = names.index(name)
            for k, held in enumerate(kb.instance_labels(i)):
                inst = (i, k)
                if held == label and inst in self.votes:
                    votes = self.votes[inst]
                    votes[label] = max(0, votes[label] - 1)
                    self.asked[inst] = 0
                    if inst not in self.queue:
                        self.queue.append(inst)


def _selection(kb: KnowledgeBase, query: Query, score: float) -> Selection:
    """A Selection record for a verification question: it teaches nothing new (beta
    now), and its score is core's verification measure (the labels at stake, times
    gamma)."""
    from curiobot.core.measures import current_beta, denominator, gamma
    from curiobot.core.strategies import Selection

    exact = current_beta(kb)
    beta = exact / denominator(kb) if kb.m else 0.0
    g = float(gamma(query.matches))
    return Selection(
        query=query,
        beta=beta,
        beta_exact=exact,
        gamma=g,
        alpha=query.level,
        delta=beta * g,
        x=query.matches,
        score=score,
        strategy="verify",
        candidates=0,
        ranking=(),
    )
