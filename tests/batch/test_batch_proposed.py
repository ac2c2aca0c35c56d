"""`proposed` against the paper's formulas, recomputed here from scratch.

For every candidate of several knowledge states: beta = prod_i |LF_i| / m * |LS| / m
of the knowledge the answer would give (Sec. 3.2.1; recomputed by building
that knowledge base), gamma = 0.5 * exp(-(x - 1) / 2) (Sec. 3.2.2) with x
counted by the simulated human from the question's words and the true scene
(not the engine's own count), delta = beta * gamma (Sec. 3.2.3). The engine's
choice must have the highest delta, and the lowest alpha among the candidates
that tie with it.
"""

from __future__ import annotations

import math

import numpy as np

from curiobot.chat.batch.config import SceneTask
from curiobot.chat.batch.runner import initial_objects, prepare
from curiobot.chat.sim.oracle import Oracle
from curiobot.core.answer import Answer
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import generate


def labels_now(kb: KnowledgeBase) -> dict[int, dict[str, str]]:
    out: dict[int, dict[str, str]] = {}
    for oid in kb.ids:
        for f in kb.features:
            label = kb.feature_label(oid, f.name)
            if label is not None:
                out.setdefault(oid, {})[f.name] = label
    return out


def beta_after(kb: KnowledgeBase, target: int, qtype: str) -> int:
    """prod_i |LF_i| * |LS| once the answer about `target` labels what it asks for."""
    known = labels_now(kb)
    j = kb.index_of(target)
    for i, f in enumerate(kb.features):
        if qtype in ("object", f.name) and f.name not in known.get(target, {}):
            # A placeholder name: only which instances are labeled matters.
            known.setdefault(target, {})[f.name] = f"new-{f.name}-{int(kb.instances[i, j])}"
    after = KnowledgeBase.from_scene(
        kb.scene, known_objects={oid: Answer.of(**lab) for oid, lab in known.items()}
    )
    value = after.ls_count()
    for count in after.lf_counts():
        value *= count
    return value


def test_proposed_follows_the_papers_formulas() -> None:
    prepared = prepare(SceneTask("random", 12, 2))
    kb = KnowledgeBase.from_scene(prepared.perceived, known_objects=initial_objects(prepared, 4))
    engine = Engine(kb, "proposed", seed=2, max_level=2)
    reader = Oracle(prepared.truth, np.random.default_rng(0))  # the paper's reading of the text
    m = kb.m
    states = 0
    while states < 5:
        scored = []
        memo: dict[tuple[int, str], int] = {}
        for q in generate(kb, max_level=2):
            key = (q.target, q.type)
            if key not in memo:
                memo[key] = beta_after(kb, q.target, q.type)
            beta = memo[key] / m ** (kb.n + 1)
            x = reader.read(q.text).x
            gamma = 0.5 * math.exp(-(x - 1) / 2) if x >= 1 else 0.0
            scored.append((beta * gamma, q.level, q))
        selection = engine.ask()
        if selection is None:
            break
        best = max(d for d, _, _ in scored)
        assert math.isclose(selection.delta, best, rel_tol=1e-12, abs_tol=0.0)
        lowest = min(a for d, a, _ in scored if math.isclose(d, best, rel_tol=1e-12))
        assert selection.alpha == lowest
        assert selection.beta_exact == memo[(selection.query.target, selection.query.type)]
        t = prepared.truth.object(prepared.to_truth[selection.query.target])
        wants = selection.query.type
        engine.tell(
            Answer.of(
                color=t.color if wants in ("object", "color") else None,
                shape=t.shape if wants in ("object", "shape") else None,
            )
        )
        states += 1
    assert states >= 3
