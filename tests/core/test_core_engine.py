"""The engine: determinism, labels as mere names, the conversation rules, strategies."""

from __future__ import annotations

from collections import Counter
from dataclasses import replace
from importlib.metadata import entry_points

import numpy as np
import pytest
from _core_support import TFEATURES, Truth, build

from curiobot.core import Answer, Engine, KnowledgeBase, KnowledgeError
from curiobot.core.strategies import (
    PAPER_STRATEGIES,
    Candidates,
    choose,
    get_strategy,
    random_choice,
    register_strategy,
    strategy_names,
)

GRID = [
    (40, 40, "red", "circle"), (150, 45, "blue", "square"), (260, 40, "red", "square"),
    (45, 150, "green", "star"), (150, 150, "pink", "star"), (255, 155, "green", "circle"),
    (40, 260, "blue", "star"), (150, 255, "red", "circle"), (260, 260, "yellow", "cross"),
    (100, 100, "yellow", "heart"), (205, 205, "pink", "cross"), (100, 205, "grey", "moon"),
]  # fmt: skip


def brute_matches(truth: Truth, kb: KnowledgeBase, query) -> list[int]:
    """Which objects the question means, read from ground truth (a tiny oracle)."""

    def fits(oid: int, parts) -> bool:
        for name, label in parts:
            have = {
                "color": truth.colors[oid],
                "shape": truth.shapes[oid],
                "object": f"{truth.colors[oid]} {truth.shapes[oid]}",
            }[name]
            if have != label:
                return False
        return True

    rel = {(kb.ids[a], r, kb.ids[b]) for a, r, b in kb.relations}
    regions = dict(zip(kb.ids, kb.regions, strict=True))
    out = []
    for oid in kb.ids:
        if not fits(oid, query.context.self_items):
            continue
        if query.context.region is not None and regions[oid] != query.context.region:
            continue
        if all(
            any((oid, li.relation, nb) in rel and fits(nb, li.neighbor) for nb in kb.ids)
            for li in query.context.local
        ):
            out.append(oid)
    return out


def run(truth: Truth, kb: KnowledgeBase, strategy: str = "proposed", seed: int = 0) -> list:
    """Answer from ground truth when exactly one object fits, else "which one?"."""
    engine = Engine(kb, strategy, seed=seed)
    log = []
    while (sel := engine.ask()) is not None:
        q = sel.query
        fits = brute_matches(truth, kb, q)
        assert len(fits) == q.matches  # the robot's x is the truth's x here
        if len(fits) == 1:
            oid = fits[0]
            full = {"color": truth.colors[oid], "shape": truth.shapes[oid]}
            answer = (
                Answer.of(**full) if q.type == "object" else Answer.of(**{q.type: full[q.type]})
            )
            engine.tell(answer)
            log.append((q.type, q.target, q.kind, q.level, q.matches, "answered"))
        else:
            engine.fail("ambiguous")
            log.append((q.type, q.target, q.kind, q.level, q.matches, "ambiguous"))
    log.append(engine.stop_reason)
    return log


def test_same_seed_same_questions() -> None:
    truth = build(GRID)
    runs = []
    for _ in range(2):
        kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red circle")
        engine = Engine(kb, "random", seed=7)
        texts = []
        while (sel := engine.ask()) is not None and len(texts) < 15:
            texts.append(sel.query.text)
            engine.fail("dont_know")
        runs.append(texts)
    assert runs[0] == runs[1] and len(runs[0]) == 15
    other = []
    for seed in (8, 9, 10):
        kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red circle")
        engine = Engine(kb, "random", seed=seed)
        other.append([engine.ask().query.text for _ in range(5)])
    assert any(o != runs[0][:5] for o in other)


def test_runs_complete_and_each_strategy_is_deterministic() -> None:
    truth = build(GRID)
    for strategy in PAPER_STRATEGIES:
        logs = [
            run(truth, KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="pink star"),
                strategy, seed=3)
            for _ in range(2)
        ]  # fmt: skip
        assert logs[0] == logs[1]
        # Information gain alone keeps posing ambiguous questions (Sec. 4.2) and can
        # hit the 10 * m cap; the others finish this scene.
        assert logs[0][-1] == ("max_questions" if strategy == "infogain" else "complete")


def _renamed(truth: Truth, colors: dict[str, str], shapes: dict[str, str]) -> Truth:
    return Truth(
        truth.scene,
        {k: colors[v] for k, v in truth.colors.items()},
        {k: shapes[v] for k, v in truth.shapes.items()},
    )


def test_labels_are_only_names() -> None:
    """Permuting the ground-truth label names leaves every question's structure alone."""
    truth = build(GRID)
    rng = np.random.default_rng(0)
    color_names = sorted(set(truth.colors.values()))
    shape_names = sorted(set(truth.shapes.values()))
    for strategy in ("proposed", "random"):
        base = None
        for trial in range(3):
            cmap = dict(zip(color_names, rng.permutation(color_names), strict=True))
            smap = dict(zip(shape_names, rng.permutation(shape_names), strict=True))
            if trial == 0:
                cmap, smap = {c: c for c in color_names}, {s: s for s in shape_names}
            t = _renamed(truth, cmap, smap)
            known = {oid: Answer.of(color=t.colors[oid], shape=t.shapes[oid]) for oid in (0, 4, 8)}
            kb = KnowledgeBase.from_scene(t.scene, features=TFEATURES, known_objects=known)
            log = run(t, kb, strategy, seed=11)
            if base is None:
                base = log
            assert log == base
        assert base[-1] == "complete" and len(base) > 3


def test_failed_questions_leave_until_knowledge_changes() -> None:
    truth = build(GRID)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red")
    engine = Engine(kb, "unambiguity", seed=1)
    first = engine.ask()
    engine.fail("ambiguous")
    seen = {first.query}
    for _ in range(5):
        sel = engine.ask()
        assert sel.query not in seen  # failed ones stay out
        seen.add(sel.query)
        engine.fail("dont_know")
    assert engine.failed == 6 and engine.outcomes == {"ambiguous": 1, "dont_know": 5}
    # An answer changes the knowledge: the failed questions come back (those about
    # objects still unlabeled; the answered one's are gone for good).
    oid = first.query.target
    engine.ask()
    engine.tell(Answer.of(color=truth.colors[oid], shape=truth.shapes[oid]), target=oid)
    assert engine.questions == 7
    back = engine.ask()
    assert back.query in seen and back.query.target != oid
    engine.fail("skipped")
    # An answer that teaches nothing keeps its question out, like a failure.
    sel = engine.ask()
    update = engine.tell(Answer.empty())
    assert not update.changed
    assert engine.ask().query != sel.query


def test_reask_picks_the_fewest_matches_for_the_target() -> None:
    truth = build(GRID)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red, star")
    engine = Engine(kb, "infogain", seed=0)
    sel = engine.ask()
    engine.fail("ambiguous")
    again = engine.ask(target=sel.query.target)
    assert again.query.target == sel.query.target and again.query != sel.query
    from curiobot.core.queries import generate

    others = [q for q in generate(kb) if q.target == sel.query.target and q != sel.query]
    assert again.query.matches == min(q.matches for q in others)
    assert engine.questions == 2
    with pytest.raises(KnowledgeError):
        engine.ask(target=1234)


def test_run_ends_after_ten_m_questions() -> None:
    truth = build(GRID)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red, star, blue")
    engine = Engine(kb, "random", seed=0)
    while engine.ask() is not None:
        engine.fail("dont_know")
    assert engine.stop_reason == "max_questions" and engine.questions == 10 * kb.m == 120
    assert engine.done and not kb.complete


def test_run_ends_when_no_candidate_is_left() -> None:
    truth = build([(50, 50, "red", "circle"), (250, 250, "blue", "square")])
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    engine = Engine(kb, "proposed", seed=0, use_global=False)
    assert engine.ask() is None and engine.stop_reason == "no_candidates"
    engine = Engine(kb, "proposed", seed=0)
    while engine.ask() is not None:
        engine.fail("ambiguous")
    assert engine.stop_reason == "no_candidates" and engine.questions < 20


def test_tell_needs_a_pending_question_and_undo_forget() -> None:
    truth = build(GRID)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    engine = Engine(kb)
    with pytest.raises(KnowledgeError, match="no question is pending"):
        engine.tell(Answer.of(color="red"))
    engine.ask()
    update = engine.tell(Answer.of(color="red", shape="circle"))
    assert update.changed and engine.pending is None and engine.can_undo
    assert engine.undo() and kb.percent == 0.0
    engine.ask()
    engine.tell(Answer.of(color="red", shape="circle"))
    assert engine.forget("circle") >= 1


def test_strategy_registry_and_entry_points() -> None:
    names = strategy_names()
    assert set(PAPER_STRATEGIES) <= set(names) and {"progress", "cover"} <= set(names)
    eps = {ep.name: ep for ep in entry_points(group="curiobot.strategies")}
    for name in PAPER_STRATEGIES:
        assert eps[name].load() is get_strategy(name)
    with pytest.raises(KnowledgeError, match=r"unknown strategy 'nope'.*proposed"):
        get_strategy("nope")

    def fewest(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
        return -c.x.astype(float)

    register_strategy("fewest-matches-test", fewest, replace=True)
    assert get_strategy("fewest-matches-test") is fewest
    with pytest.raises(KnowledgeError, match="already exists"):
        register_strategy("proposed", fewest)
    truth = build(GRID)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red")
    sel = Engine(kb, "fewest-matches-test").ask()
    assert sel.x == 1 and sel.strategy == "fewest-matches-test"
    with pytest.raises(KnowledgeError, match="returned"):
        Engine(kb, lambda c, kb: np.zeros(3)).ask()


def test_random_is_uniform_over_candidates() -> None:
    size = 8
    c = Candidates(
        type=np.zeros(size, dtype=np.int8), target=np.arange(size), x=np.ones(size, dtype=np.int64),
        alpha=np.array([1, 1, 2, 2, 3, 3, 1, 2], dtype=np.int8), beta=np.ones(size, dtype=np.int64),
        gamma=np.full(size, 0.5), seed=0, m=8, n=2,
    )  # fmt: skip
    counts = Counter()
    draws = 4000
    for seed in range(draws):
        cs = replace(c, seed=seed)
        counts[choose(random_choice(cs, None), cs.alpha, seed)] += 1
    expected = draws / size
    assert set(counts) == set(range(size))
    assert all(abs(v - expected) < 5 * np.sqrt(expected) for v in counts.values())


def _scene12_engine() -> Engine:
    from curiobot.scenes.bundled import PAPER_KNOWS, load_bundled
    from curiobot.scenes.perception import perceive
    from curiobot.scenes.render import render

    kb = KnowledgeBase.from_scene(perceive(render(load_bundled("scene12"))), knows=PAPER_KNOWS)
    return Engine(kb, "proposed", seed=0, reading="paper")


def test_a_pointed_question_counts_and_failing_it_bars_no_candidate() -> None:
    from curiobot.core.queries import Context, Query

    engine = _scene12_engine()
    first = engine.ask()
    assert first is not None
    engine.fail("dont_know")
    target = first.query.target
    query = Query("object", target, Context((), (), None), 0, 1, "the marked one?", "pointed")
    before = engine.ask(target=target)
    assert before is not None
    engine.fail("skipped")
    pointed = engine.point(query)
    assert pointed is not None and pointed.query is query and engine.questions == 3
    engine.fail("dont_know")  # no index row to bar: the other wordings stay
    again = engine.ask(target=target)
    assert again is not None and again.query.target == target
    with pytest.raises(KnowledgeError):
        engine.point(replace(query, target=10_000))


def test_ask_avoids_objects_while_others_are_left() -> None:
    engine = _scene12_engine()
    first = engine.ask()
    assert first is not None
    engine.fail("skipped")
    seen = [first.query.target]
    for _ in range(4):
        s = engine.ask(avoid=tuple(seen))
        assert s is not None and s.query.target not in seen
        seen.append(s.query.target)
        engine.fail("skipped")
