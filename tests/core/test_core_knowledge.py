"""The knowledge base: SPEC's invariants under random answers, the update policy
(propagation, conflicts, undo, forget), initial knowledge, and learned models
that outlive a scene."""

from __future__ import annotations

import json

import pytest
from _core_support import COLORS, CORE_PROFILE, TFEATURES, build
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.core import Answer, KnowledgeBase, KnowledgeError, Memory
from curiobot.core.features import OBJECT
from curiobot.scenes.model import PerceivedObject, PerceivedScene

LABELS_C = ("red", "blue", "green")
LABELS_S = ("circle", "square", "star")


def check_invariants(kb: KnowledgeBase) -> None:
    """SPEC section 2, computed independently of the KB's own counters."""
    ids = set(kb.ids)
    ls, us = set(kb.labeled_objects), set(kb.unlabeled_objects)
    assert ls | us == ids and not (ls & us)  # LS and US partition S
    assert ls == {oid for oid in ids if kb.label_of(oid) is not None}
    for i, f in enumerate(kb.features):
        labeled = {oid for oid in ids if kb.feature_label(oid, f.name) is not None}
        unlabeled = ids - labeled
        assert kb.lf_counts()[i] == len(labeled)
        assert len(labeled) + len(unlabeled) == kb.m  # |LF_i| + |UF_i| = m
        # Labels belong to instances: objects sharing an instance share the label.
        by_instance: dict[int, set] = {}
        for j, oid in enumerate(kb.ids):
            by_instance.setdefault(int(kb.instances[i, j]), set()).add(
                kb.feature_label(oid, f.name)
            )
        assert all(len(v) == 1 for v in by_instance.values())
    for j, oid in enumerate(kb.ids):
        given_label = kb.noncompositional_label_at(j)
        parts = [kb.feature_label(oid, f.name) for f in kb.features]
        if given_label is not None:
            assert kb.label_of(oid) == given_label
        elif all(p is not None for p in parts):
            assert kb.label_of(oid) == " ".join(parts)  # "<color> <shape>"
        else:
            assert kb.label_of(oid) is None
    expected = 100 * (len(ls) + sum(kb.lf_counts())) / ((kb.n + 1) * kb.m)
    assert kb.percent == pytest.approx(expected)
    assert kb.complete == (ls == ids)


@st.composite
def small_scenes(draw):
    m = draw(st.integers(1, 7))
    rows = [
        (20 + 40 * k, 20 + 31 * (k % 4), draw(st.sampled_from(LABELS_C)),
         draw(st.sampled_from(LABELS_S)))
        for k in range(m)
    ]  # fmt: skip
    return build(rows)


answers = st.builds(
    Answer.of,
    color=st.none() | st.sampled_from((*LABELS_C, "pink")),
    shape=st.none() | st.sampled_from((*LABELS_S, "heart")),
    object=st.none() | st.sampled_from(("mug", "box", "red circle")),
)
steps = st.one_of(
    st.tuples(st.just("answer"), st.integers(0, 6), answers),
    st.tuples(st.just("undo"), st.just(0), st.just(None)),
    st.tuples(st.just("forget"), st.just(0), st.sampled_from(LABELS_C + LABELS_S + ("mug",))),
)


@settings(parent=settings.get_profile(CORE_PROFILE), max_examples=1000)
@given(truth=small_scenes(), seq=st.lists(steps, min_size=1, max_size=12))
def test_invariants_after_every_step_of_random_answer_sequences(truth, seq) -> None:
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    check_invariants(kb)
    for op, k, arg in seq:
        oid = kb.ids[k % kb.m]
        if op == "answer":
            before = {o: kb.label_of(o) for o in kb.ids}
            update = kb.apply(oid, arg)
            # Never silently overwritten: what was labeled keeps its label.
            assert all(kb.label_of(o) == lab for o, lab in before.items() if lab is not None)
            assert update.changed == bool(update.learned)
        elif op == "undo":
            kb.undo()
        else:
            try:
                kb.forget(arg)
            except KnowledgeError:
                assert arg not in kb.known_labels()
        check_invariants(kb)


def _kb(rows, **kw) -> tuple[KnowledgeBase, object]:
    truth = build(rows)
    return KnowledgeBase.from_scene(truth.scene, features=TFEATURES, **kw), truth


ROWS = [(50, 50, "red", "circle"), (150, 50, "red", "square"), (250, 50, "blue", "square")]


def test_propagation_labels_every_object_with_the_instance() -> None:
    kb, _ = _kb(ROWS, knows="")
    update = kb.apply(1, Answer.of(color="red", shape="square", object="red square"))
    assert update.learned == (("color", "red"), ("shape", "square"))
    assert update.object_label == "red square"
    assert update.propagated == 2  # object 0 became red, object 2 a square
    assert kb.feature_label(0, "color") == "red" and kb.feature_label(2, "shape") == "square"
    assert kb.label_of(0) is None and kb.label_of(1) == "red square"
    assert update.before == 0.0 and update.after == pytest.approx(100 * 5 / 9)


def test_conflicts_are_recorded_never_overwritten() -> None:
    kb, _ = _kb(ROWS, knows="red")
    update = kb.apply(0, Answer.of(color="blue", shape="circle"))
    assert [(c.object_id, c.feature, c.known, c.given) for c in update.conflicts] == [
        (0, "color", "red", "blue")
    ]
    assert update.learned == (("shape", "circle"),)
    assert kb.feature_label(0, "color") == "red" and kb.label_of(0) == "red circle"
    assert kb.conflicts == update.conflicts
    # An object label that contradicts the composed one is a conflict too.
    update = kb.apply(0, Answer.of(object="mug"))
    assert update.conflicts[0].feature == OBJECT and kb.label_of(0) == "red circle"
    assert len(kb.conflicts) == 2


def test_undo_and_forget() -> None:
    kb, truth = _kb(ROWS, knows="")
    assert not kb.undo()  # initial knowledge is where undo stops
    kb.apply(1, truth.answer(1))
    kb.apply(2, truth.answer(2))
    assert kb.percent == pytest.approx(100 * 7 / 9)
    assert kb.undo() and kb.label_of(2) is None and kb.label_of(1) == "red square"
    assert kb.forget("square") == 1  # one shape instance
    assert kb.label_of(1) is None and kb.feature_label(1, "color") == "red"
    assert "square" not in kb.known_labels()
    assert all(m.label != "square" for m in kb.memory().models)
    assert kb.undo() and kb.label_of(1) == "red square"
    with pytest.raises(KnowledgeError, match="made of 'red' and 'square'"):
        kb.forget("red square")
    with pytest.raises(KnowledgeError, match="does not know the label 'purple'"):
        kb.forget("purple")


def test_non_compositional_labels() -> None:
    kb, _ = _kb(ROWS, knows="")
    update = kb.apply(2, Answer.of(object="mug"))
    assert update.learned == ((OBJECT, "mug"),) and kb.label_of(2) == "mug"
    assert kb.feature_label(2, "color") is None  # features stay unknown
    assert "mug" in kb.known_labels()
    assert kb.forget("mug") == 1 and kb.label_of(2) is None


def test_white_and_black_are_known_from_the_start() -> None:
    kb, _ = _kb([(50, 50, "black", "circle"), (150, 50, "red", "star")], knows="")
    assert kb.feature_label(0, "color") == "black"
    assert {"white", "black"} <= set(kb.known_labels())
    assert kb.initial_summary() == {"colors": [], "shapes": [], "objects": []}


def test_knows_string_becomes_models_matched_to_instances() -> None:
    kb, _ = _kb(ROWS, knows="pink star, Red  Circle, blue heart")
    assert kb.feature_label(0, "color") == "red" and kb.label_of(0) == "red circle"
    assert kb.feature_label(2, "color") == "blue" and kb.label_of(2) is None
    assert kb.initial_summary() == {
        "colors": ["pink", "red", "blue"],
        "shapes": ["star", "circle", "heart"],
        "objects": ["pink star", "red circle", "blue heart"],
    }
    with pytest.raises(KnowledgeError, match="cannot read 'pink blob'"):
        _kb(ROWS, knows="pink blob")


def test_known_objects_for_batch_mode() -> None:
    kb, _truth = _kb(ROWS, known_objects={2: _answer(ROWS, 2), 0: _answer(ROWS, 0)})
    assert kb.label_of(0) == "red circle" and kb.label_of(2) == "blue square"
    assert kb.label_of(1) == "red square"  # through the two instances
    assert kb.initial_summary() == {
        "colors": ["red", "blue"],
        "shapes": ["circle", "square"],
        "objects": ["red circle", "blue square"],
    }
    assert not kb.undo()


def _answer(rows, k: int) -> Answer:
    return Answer.of(color=rows[k][2], shape=rows[k][3])


def test_the_kb_never_takes_ground_truth() -> None:
    from curiobot.scenes.model import Scene, SceneObject

    truth = Scene(100, 100, (SceneObject(0, 10, 10, "red", "circle", 10, 0),))
    with pytest.raises(KnowledgeError, match="perceived scene"):
        KnowledgeBase.from_scene(truth, features=TFEATURES)  # type: ignore[arg-type]


def test_errors_are_one_line() -> None:
    kb, _ = _kb(ROWS)
    with pytest.raises(KnowledgeError, match="no object with id 99"):
        kb.apply(99, Answer.of(color="red"))
    with pytest.raises(KnowledgeError, match="unknown feature 'size'"):
        kb.apply(0, Answer.of(size="large"))
    with pytest.raises(KnowledgeError):
        Answer.of(color="   ")
    err = KnowledgeError("two\nlines")
    assert "\n" not in str(err)


# --- learned models and their file -------------------------------------------


def test_memory_json_and_text_round_trip() -> None:
    kb, truth = _kb(ROWS, knows="pink star")
    kb.apply(2, truth.answer(2))
    kb.apply(0, Answer.of(object="mug"))
    memory = kb.memory()
    again = Memory.from_json(json.loads(json.dumps(memory.to_json())))
    assert again == memory
    assert Memory.from_text(json.dumps(memory.to_json(), indent=2)) == memory
    assert {"blue", "square", "pink", "star"} <= {m.label for m in memory.models}
    assert [o.label for o in memory.objects] == ["mug"]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ("[]", "must hold a JSON object"),
        ('{"format": "curiobot-knowledge", "version": 99, "models": []}', "version 99"),
        ('{"format": "other", "version": 1}', "not a curiobot knowledge file"),
        ('{"format": "curiobot-knowledge", "version": 1, "models": [{"feature": "color"}]}',
         "model 0 needs"),
        ('{"format": "curiobot-knowledge", "version": 1, "models": '
         '[{"feature": "color", "label": "red", "value": [1, "x"]}]}', "finite number"),
    ],
)  # fmt: skip
def test_corrupt_knowledge_files_are_refused(content: str, message: str) -> None:
    with pytest.raises(KnowledgeError, match=message) as info:
        Memory.from_text(content)
    assert "\n" not in str(info.value)


def _shifted(color: str, dl: float) -> tuple[float, float, float]:
    lab = COLORS[color]
    return (lab[0] + dl, lab[1], lab[2])


def test_learning_carries_to_another_scene_through_the_models() -> None:
    kb, truth = _kb(ROWS, knows="")
    kb.apply(2, truth.answer(2))  # blue square
    kb.apply(0, Answer.of(object="mug"))  # the red circle is a mug
    memory = kb.memory()
    # A new scene: other ids, other places, slightly different measurements,
    # and id 2 is now a red object (learning is by value, never by id).
    s = build([(0, 0, "red", "circle")]).scene.objects[0].shape_descriptor
    square = build([(0, 0, "red", "square")]).scene.objects[0].shape_descriptor
    objs = (
        PerceivedObject(7, 30, 40, _shifted("blue", 3.0), square, 1, 1),
        PerceivedObject(2, 200, 40, _shifted("red", -2.0), square, 2, 1),
        PerceivedObject(9, 120, 200, _shifted("red", 1.0), s, 2, 3),
    )
    kb2 = KnowledgeBase.from_scene(
        PerceivedScene(300, 300, objs), features=TFEATURES, memory=memory
    )
    assert kb2.label_of(7) == "blue square"
    assert kb2.feature_label(2, "shape") == "square" and kb2.feature_label(2, "color") is None
    assert kb2.label_of(9) == "mug"  # the object model: all its features match
    assert kb2.initial_summary()["objects"] == ["mug"]


def test_relabel_changes_one_instance_only_and_undoes() -> None:
    truth = build(
        [(40, 40, "red", "circle"), (120, 40, "red", "square"), (200, 40, "blue", "star")]
    )
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    kb.apply(0, Answer.of(color="red", shape="circle"))
    kb.apply(2, Answer.of(color="red", shape="star"))  # a wrong answer: blue called red
    check_invariants(kb)
    blue_instance = int(kb.instances[0, kb.index_of(2)])
    assert kb.relabel("color", blue_instance, "Blue") == "red"
    check_invariants(kb)
    assert kb.feature_label(2, "color") == "blue"
    assert kb.feature_label(0, "color") == kb.feature_label(1, "color") == "red"
    assert kb.label_of(2) == "blue star"
    assert kb.undo()
    assert kb.feature_label(2, "color") == "red"
    with pytest.raises(KnowledgeError):
        kb.relabel("color", 99, "blue")
    with pytest.raises(KnowledgeError):
        kb.relabel("size", 0, "big")
