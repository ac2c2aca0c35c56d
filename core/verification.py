"""Verification questions: a yes/no question about a label the robot already holds.

"Is the color of the circle in the top left corner of the scene red?" An open
question asks for a label the robot lacks; a verification question asks
whether a label it holds is right. A policy that doubts its labels (batch
mode's noise policy, the chat's --verify) asks one right after an answer
taught a label, to confirm it with a second answer.

The question must be unambiguous (x = 1) and its context must not rest on the
labels in doubt, or a wrong label would vouch for itself. So it is chosen on a
shadow knowledge base that lacks the doubted labels, among the candidates of
one of the instance's objects, lowest level first; its text is the open
question's context in the yes/no template of templates.toml ([verify]), and it
is scored by `core.measures.verification_score` (the labels at stake, times
gamma).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass, replace

import numpy as np

from curiobot.core.answer import Answer
from curiobot.core.features import OBJECT
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.measures import verification_score
from curiobot.core.queries import Query, templates

#: A feature instance: (feature index, instance code).
Instance = tuple[int, int]


@dataclass(frozen=True, slots=True)
class Verification:
    """A verification question and what it checks.

    `query.text` is the yes/no question and `query.asserted` the held labels
    it asks about; `open_text` is the open question of the same context (a
    policy keeps it to avoid asking the same context twice); `instances` are
    the instances whose labels the answer confirms or refutes; `score` is
    `verification_score`.
    """

    query: Query
    open_text: str
    instances: tuple[Instance, ...]
    score: float

    def answer_if_yes(self) -> Answer:
        """What a "yes" says: the asserted labels, as an answer about the target."""
        return Answer.of(**dict(self.query.asserted))


def shadow(kb: KnowledgeBase, hide: Collection[Instance]) -> KnowledgeBase:
    """A knowledge base with the same labels as kb except the hidden instances'."""
    known: dict[int, Answer] = {}
    for j, oid in enumerate(kb.ids):
        labels: dict[str, str] = {}
        for i, f in enumerate(kb.features):
            k = int(kb.instances[i, j])
            label = kb.instance_label(i, k)
            if label is not None and (i, k) not in hide:
                labels[f.name] = label
        if labels:
            known[oid] = Answer.of(**labels)
    return KnowledgeBase.from_scene(kb.scene, features=kb.features, known_objects=known)


def verification(
    kb: KnowledgeBase,
    instance: Instance,
    *,
    hide: Collection[Instance] = (),
    used: Collection[str] = (),
    max_level: int = 3,
) -> Verification | None:
    """An unambiguous yes/no question about a labeled instance's label, or None.

    It asks about one of the instance's objects: the feature question, or
    the object question when that checks more doubted labels at once (both
    of the object's feature labels in `hide`). Its context rests on no label
    of `hide` (the instance's own is always hidden) and is not one of `used`
    (open question texts already asked). Lower levels are tried first: they
    are cheaper to build and easier for a person to answer; then the
    question checking the most doubted labels, then the shortest.
    """
    from curiobot.core.readings.paper import CandidateIndex

    i, k = instance
    if kb.instance_label(i, k) is None:
        return None
    members = [int(j) for j in np.flatnonzero(kb.instances[i] == k)]
    hidden = {instance, *hide}
    ghost = shadow(kb, hidden)
    best: tuple[tuple[int, int, int], Query] | None = None
    for level in range(1, max_level + 1):
        index = CandidateIndex(ghost, max_level=level)
        for j in members:
            rows, types = index.candidate_rows(target=j)
            x = index.x[rows]
            for row, t in zip(rows[x == 1].tolist(), types[x == 1].tolist(), strict=True):
                if t not in (0, i + 1):
                    continue
                q = index.query(int(row), int(t))
                if q.text in used:
                    continue
                covers = sum(
                    1
                    for i2 in range(kb.n)
                    if (t == 0 or i2 == i) and (i2, int(kb.instances[i2, j])) in hidden
                )
                key = (-covers, q.level, len(q.text))
                if best is None or key < best[0]:
                    best = (key, q)
        if best is not None:
            break
    if best is None:
        return None
    return _phrase(kb, best[1], instance)


def _phrase(kb: KnowledgeBase, query: Query, instance: Instance) -> Verification:
    j = kb.index_of(query.target)
    checked = tuple(
        (i2, int(kb.instances[i2, j]))
        for i2 in range(kb.n)
        if query.type == OBJECT or kb.features[i2].name == query.type
    )
    # Only held labels are asked about: an object question about an object with
    # an unlabeled feature asserts the others ("a red object").
    checked = tuple(c for c in checked if kb.instance_label(*c) is not None)
    asserted = tuple((kb.features[i2].name, kb.instance_label(i2, k2) or "") for i2, k2 in checked)
    if query.type == OBJECT:
        said = templates().head(kb.features, asserted)
        noun = True
    else:
        said = asserted[0][1]
        noun = kb.features[instance[0]].is_noun
    text = templates().verification(query.text, query.type, said, noun)
    asked = replace(query, text=text, asserted=asserted)
    score = verification_score(kb, *instance, query.matches)
    return Verification(asked, query.text, checked, score)
