"""Core with the real perception: learned models built from canonical values and
from one rendered scene recognise the objects of another rendered scene."""

from __future__ import annotations

import pytest

from curiobot.core import Answer, Engine, KnowledgeBase

generator = pytest.importorskip("curiobot.scenes.generator")
render = pytest.importorskip("curiobot.scenes.render")
perception = pytest.importorskip("curiobot.scenes.perception")


def _perceived(m: int, seed: int):
    truth = generator.scene_for_seed(m, seed)
    perceived = perception.perceive(render.render(truth))
    to_truth = perception.match_truth(perceived, truth)
    by_id = {o.id: o for o in truth.objects}
    return perceived, {pid: by_id[tid] for pid, tid in to_truth.items()}


def _solve(kb: KnowledgeBase, truth: dict) -> Engine:
    engine = Engine(kb, "proposed", seed=0)
    while (sel := engine.ask()) is not None:
        q = sel.query
        if q.matches != 1:
            engine.fail("ambiguous")
            continue
        o = truth[q.target]
        labels = {"color": o.color, "shape": o.shape}
        engine.tell(
            Answer.of(**labels) if q.type == "object" else Answer.of(**{q.type: labels[q.type]})
        )
    return engine


def test_knows_string_and_carry_over_between_rendered_scenes() -> None:
    first, truth1 = _perceived(20, 5)
    kb = KnowledgeBase.from_scene(first, knows="pink star, green arrow, blue heart, yellow cross")
    for pid, o in truth1.items():  # what the canonical models recognise is right
        for feature, label in (("color", o.color), ("shape", o.shape)):
            known = kb.feature_label(pid, feature)
            assert known in (None, label)
    assert _solve(kb, truth1).stop_reason == "complete"
    assert all(kb.label_of(pid) == f"{o.color} {o.shape}" for pid, o in truth1.items())
    memory = kb.memory()
    second, truth2 = _perceived(20, 6)
    kb2 = KnowledgeBase.from_scene(second, memory=memory)
    learned = {(f, lab) for f in ("color", "shape") for lab in memory.labels(f)}
    carried = 0
    for pid, o in truth2.items():
        for feature, label in (("color", o.color), ("shape", o.shape)):
            known = kb2.feature_label(pid, feature)
            assert known in (None, label)  # never a wrong label
            if (feature, label) in learned:
                assert known == label  # every learned label is recognised
                carried += 1
    assert carried > 20 and kb2.percent > 50
