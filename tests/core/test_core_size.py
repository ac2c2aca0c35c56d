"""A third feature, size, plugs in as data: no code in core changes.

Here size is a feature of the test's own (instances from an area threshold),
to show that any feature type plugs in; tests/core/test_core_sizes.py uses
core's SIZE. With three features an object can have two labeled features and
still be unlabeled, so the kinds with two self contexts (Level 1 "two_self",
Level 3 "two_self_local" and "two_self_global") arise.
"""

from __future__ import annotations

from collections.abc import Sequence

from _core_support import COLORS, SHAPES, TCOLOR, TSHAPE

from curiobot.core import Answer, Engine, FeatureType, KnowledgeBase
from curiobot.core.queries import generate
from curiobot.scenes.model import PerceivedObject, PerceivedScene

SIZES = {"small": (100.0,), "large": (1000.0,)}


def size_instances(scene: PerceivedScene) -> list[int]:
    return [0 if o.area < 500 else 1 for o in scene.objects]


def size_values(scene: PerceivedScene) -> list[tuple[float, ...]]:
    return [(float(o.area),) for o in scene.objects]


def same_size(a: Sequence[float], b: Sequence[float]) -> bool:
    return (a[0] < 500) == (b[0] < 500)


def canonical_size(name: str) -> tuple[float, ...]:
    return SIZES[name]


SIZE = FeatureType("size", "adjective", size_instances, size_values, same_size, canonical_size)
FEATURES = (SIZE, TCOLOR, TSHAPE)

# (x, y, size, color, shape); the robot knows "large red" and "circle".
ROWS = [
    (50, 50, "large", "red", "square"),  # 0: large red, shape unknown
    (250, 50, "small", "red", "circle"),  # 1: red circle, size unknown
    (50, 250, "large", "blue", "circle"),  # 2
    (250, 250, "small", "green", "star"),  # 3
]


def scene() -> tuple[PerceivedScene, dict[int, dict[str, str]]]:
    objs, truth = [], {}
    ids: dict[tuple[str, str], int] = {}
    for k, (x, y, size, color, shape) in enumerate(ROWS):
        objs.append(
            PerceivedObject(
                k, x, y, COLORS[color], SHAPES[shape],
                ids.setdefault(("c", color), len(ids)), ids.setdefault(("s", shape), len(ids)),
                area=SIZES[size][0],
            )
        )  # fmt: skip
        truth[k] = {"size": size, "color": color, "shape": shape}
    return PerceivedScene(300, 300, tuple(objs)), truth


def test_size_feature_gives_two_self_context_kinds() -> None:
    perceived, _ = scene()
    kb = KnowledgeBase.from_scene(perceived, features=FEATURES, knows="large red, circle")
    assert kb.feature_label(0, "size") == "large" and kb.feature_label(0, "color") == "red"
    assert kb.label_of(0) is None  # its shape is unknown
    queries = generate(kb)
    kinds = {q.kind for q in queries}
    assert {"two_self", "two_self_local", "two_self_global"} <= kinds
    texts = {(q.kind, q.text, q.matches) for q in queries if q.target == 0}
    assert ("two_self", "What is the shape of the large red object?", 1) in texts
    assert ("self", "What is the shape of the large object?", 2) in texts
    assert ("self", "What is the label of the red object?", 2) in texts
    assert (
        "two_self_global",
        "What is the shape of the large red object in the top left corner of the scene?",
        1,
    ) in texts
    two_local = [q for q in queries if q.kind == "two_self_local"]
    assert all(q.level == 3 and len(q.context.self_items) == 2 for q in two_local)
    # The red circle (1) is described by two self items too: "the red circle".
    assert any(q.text == "What is the size of the red circle?" for q in queries)
    assert kb.initial_summary() == {
        "sizes": ["large"],
        "colors": ["red"],
        "shapes": ["circle"],
        "objects": [],
    }


def test_size_run_completes_with_three_part_labels() -> None:
    perceived, truth = scene()
    kb = KnowledgeBase.from_scene(perceived, features=FEATURES, knows="large red, circle")
    engine = Engine(kb, "proposed", seed=0)
    while (sel := engine.ask()) is not None:
        q = sel.query
        if q.matches != 1:
            engine.fail("ambiguous")
            continue
        labels = truth[q.target]
        engine.tell(
            Answer.of(**labels) if q.type == "object" else Answer.of(**{q.type: labels[q.type]})
        )
    assert engine.stop_reason == "complete"
    assert kb.label_of(0) == "large red square" and kb.label_of(3) == "small green star"
    assert kb.percent == 100.0


# --- core's own size feature: classes of the perceived areas -------------------------


def test_core_size_feature_from_perceived_areas() -> None:
    from curiobot.core.features import features_named
    from curiobot.scenes.model import Scene, SceneObject
    from curiobot.scenes.perception import match_truth, perceive
    from curiobot.scenes.render import render
    from curiobot.scenes.sizes import truth_sizes

    rows = [
        ("red", "circle", 100, 100, 36), ("red", "circle", 300, 100, 16),
        ("blue", "octagon", 500, 100, 36), ("green", "square", 100, 350, 18),
    ]  # fmt: skip
    truth = Scene(640, 480, tuple(
        SceneObject(i, float(x), float(y), c, s, float(r), 0.0)
        for i, (c, s, x, y, r) in enumerate(rows)
    ))  # fmt: skip
    perceived = perceive(render(truth))
    to_truth = match_truth(perceived, truth)
    features = features_named(["size", "shape", "color"])
    assert [f.name for f in features] == ["color", "shape", "size"]  # one order, whatever asked
    kb = KnowledgeBase.from_scene(perceived, features=features, knows="large red circle")
    big = next(o.id for o in perceived.objects if to_truth[o.id] == 0)
    small = next(o.id for o in perceived.objects if to_truth[o.id] == 1)
    assert kb.label_of(big) == "large red circle"  # size is said first
    assert kb.feature_label(small, "size") is None and kb.label_of(small) is None
    assert kb.initial_summary()["sizes"] == ["large"]
    sizes = truth_sizes(truth)
    engine = Engine(kb, "proposed", seed=0)
    while (sel := engine.ask()) is not None:
        q = sel.query
        if q.matches != 1:
            engine.fail("ambiguous")
            continue
        t = truth.object(to_truth[q.target])
        labels = {"color": t.color, "shape": t.shape, "size": sizes[t.id]}
        one = labels if q.type == "object" else {q.type: labels[q.type]}
        engine.tell(Answer.of(**one))
    assert engine.stop_reason == "complete"
    assert kb.label_of(small) == "small red circle"
    # A learned size is a class, so it carries over to another scene's larger objects.
    memory = kb.memory()
    assert {m.label for m in memory.models if m.feature == "size"} == {"small", "large"}
