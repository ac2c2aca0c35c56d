"""The knowledge base K = <S, LS, US, LF, UF> over one perceived scene (Sec. 3).

Labels belong to feature instances, not to objects: labeling an instance
labels every object that has it (SPEC section 2). An object is labeled (in LS)
when it has an object label: a non-compositional one given by the human
("mug"), which belongs to its combination of feature instances, or by default
the composition "<color> <shape>" once all its features are labeled. So LS and
US partition S and |LF_i| + |UF_i| = m hold by construction after every update,
where |LF_i| counts the objects whose i-th feature is labeled.

Update policy. An answer is applied to its target's instances:
- a label for an unlabeled instance is learned, and so labels every object
  that has the instance ("propagation");
- a label that differs from the one an instance already has is a conflict: it
  is recorded in `conflicts` and the known label stays. The robot never
  silently overwrites what it was told; the user can `forget` the old label
  (or `undo`) and answer again;
- an object label equal to the composition of the given feature labels adds
  nothing; any other object label is non-compositional and is learned for the
  target's combination of instances, or is a conflict if that combination is
  already labeled otherwise.
Every update that changes or records anything can be undone (`undo`), and one
label can be forgotten everywhere (`forget`), models included.

The knowledge base never reads ground truth: its input is a PerceivedScene, and
initial knowledge arrives as learned models (`knows`, `memory`) or as labels
of objects of the scene (`known_objects`, for batch mode).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from curiobot.core.answer import Answer
from curiobot.core.errors import KnowledgeError
from curiobot.core.features import (
    DEFAULT_FEATURES,
    OBJECT,
    FeatureType,
    Value,
    check_features,
    compose,
    parse_known_item,
)
from curiobot.core.memory import Memory, Model, ObjectModel
from curiobot.scenes.model import PerceivedScene

Combo = tuple[int, ...]


@dataclass(frozen=True, slots=True)
class Conflict:
    """An answer that contradicted a known label; the known label was kept."""

    object_id: int
    feature: str  # a feature name, or "object"
    known: str
    given: str


@dataclass(frozen=True, slots=True)
class Update:
    """What one answer changed.

    `learned` lists the (feature or "object", label) pairs newly learned for the
    target's instances; `object_label` is the target's label when this update
    labeled it; `propagated` counts the OTHER objects that gained a label
    through the same instances; `before` and `after` are knowledge percentages.
    """

    target: int
    learned: tuple[tuple[str, str], ...]
    object_label: str | None
    propagated: int
    conflicts: tuple[Conflict, ...]
    before: float
    after: float

    @property
    def changed(self) -> bool:
        return bool(self.learned)


@dataclass(frozen=True, slots=True)
class _Snapshot:
    """Everything an update or a forget can change, for `undo`."""

    labels: tuple[tuple[str | None, ...], ...]
    object_labels: tuple[tuple[Combo, str], ...]
    conflicts: tuple[Conflict, ...]
    carried: Memory


class KnowledgeBase:
    """K = <S, LS, US, LF, UF> over a perceived scene; build it with `from_scene`."""

    def __init__(self, scene: PerceivedScene, features: Sequence[FeatureType]) -> None:
        if not isinstance(scene, PerceivedScene):
            raise KnowledgeError("the knowledge base needs a perceived scene, not ground truth")
        self.scene = scene
        self.features: tuple[FeatureType, ...] = check_features(features)
        objs = scene.objects
        self.ids: tuple[int, ...] = tuple(o.id for o in objs)
        self._index: dict[int, int] = {oid: i for i, oid in enumerate(self.ids)}
        self.xy = np.array([(o.x, o.y) for o in objs], dtype=float).reshape(-1, 2)
        n, m = len(self.features), len(objs)
        # Dense instance codes per feature, in order of first appearance, so that
        # nothing downstream depends on perception's numbering.
        self.instances = np.zeros((n, m), dtype=np.int32)
        self._members: list[list[np.ndarray]] = []
        self._protos: list[list[Value]] = []
        for i, f in enumerate(self.features):
            codes: dict[int, int] = {}
            found, values = f.instances(scene), f.values(scene)
            if len(found) != m or len(values) != m:
                raise KnowledgeError(f"feature {f.name!r} does not read every object of the scene")
            for j in range(m):
                self.instances[i, j] = codes.setdefault(int(found[j]), len(codes))
            members = [np.flatnonzero(self.instances[i] == k) for k in range(len(codes))]
            self._members.append(members)
            self._protos.append([_medoid([values[j] for j in mem]) for mem in members])
        self.instance_sizes: tuple[np.ndarray, ...] = tuple(
            np.array([len(mem) for mem in ms], dtype=np.int64) for ms in self._members
        )
        self._combo_of: list[Combo] = [
            tuple(int(v) for v in self.instances[:, j]) for j in range(m)
        ]
        combos: dict[Combo, list[int]] = {}
        for j, c in enumerate(self._combo_of):
            combos.setdefault(c, []).append(j)
        self._combos = {c: np.array(v, dtype=np.int64) for c, v in combos.items()}
        self._labels: list[list[str | None]] = [[None] * len(ms) for ms in self._members]
        self._object_labels: dict[Combo, str] = {}
        self._conflicts: list[Conflict] = []
        self._carried = Memory()
        self._history: list[_Snapshot] = []
        self._initial: Mapping[str, tuple[str, ...]] = MappingProxyType({})
        self._geometry: tuple[np.ndarray, tuple[tuple[int, str, int], ...]] | None = None
        #: Bumped whenever a label in this scene changes, so that caches
        #: (the candidate index, the beta table) know when to refresh.
        self.version = 0
        self._cache_version = -1
        self._labeled = np.zeros((n, m), dtype=bool)
        self._ls = np.zeros(m, dtype=bool)

    # --- construction -----------------------------------------------------

    @classmethod
    def from_scene(
        cls,
        scene: PerceivedScene,
        *,
        features: Sequence[FeatureType] = DEFAULT_FEATURES,
        knows: str | None = None,
        known_objects: Mapping[int, Answer] | None = None,
        memory: Memory | None = None,
    ) -> KnowledgeBase:
        """A knowledge base for a scene, with initial knowledge.

        `memory` is what a saved knowledge base carries in; `knows` is a string
        such as "pink star, green arrow" that becomes learned models from the
        canonical values of those labels; both are matched against the scene's
        instances. `known_objects` gives the labels of objects of the scene
        (perceived id -> Answer). The preknown labels (white and black) are
        always known.
        """
        kb = cls(scene, features)
        models: list[Model] = []
        initial: dict[str, list[str]] = {f.name: [] for f in kb.features}
        initial_objects: list[str] = []
        for f in kb.features:
            for label in f.preknown:
                value = f.canonical_or_none(label)
                if value is None:
                    raise KnowledgeError(f"no canonical {f.name} value for {label!r}")
                models.append(Model(f.name, label, value))
        if memory is not None:
            models.extend(memory.models)
        for item in _split_items(knows):
            parts = parse_known_item(kb.features, item)
            for f, label, value in parts:
                models.append(Model(f.name, label, value))
            if len(parts) == len(kb.features):
                by_name = {f.name: label for f, label, _ in parts}
                initial_objects.append(compose(kb.features, [by_name[f.name] for f in kb.features]))
        kb._carried = Memory(tuple(models), memory.objects if memory is not None else ())
        kb._match_models()
        if known_objects:
            for oid in sorted(known_objects):
                answer = known_objects[oid]
                kb._apply(kb.index_of(oid), answer)
                given = [answer.get(f.name) for f in kb.features]
                if answer.object is not None:
                    initial_objects.append(answer.object)
                elif all(g is not None for g in given):
                    initial_objects.append(compose(kb.features, [g or "" for g in given]))
                for f, g in zip(kb.features, given, strict=True):
                    if g is not None:
                        initial[f.name].append(g)
        for model in kb._carried.models:
            if model.feature in initial:
                initial[model.feature].append(model.label)
        for om in kb._carried.objects:
            initial_objects.append(om.label)
        summary: dict[str, tuple[str, ...]] = {}
        for f in kb.features:
            pre = set(f.preknown)
            summary[f"{f.name}s"] = tuple(
                lab for lab in dict.fromkeys(initial[f.name]) if lab not in pre
            )
        summary["objects"] = tuple(dict.fromkeys(initial_objects))
        kb._initial = MappingProxyType(summary)
        # Initial knowledge is where undo stops.
        kb._history.clear()
        kb.version += 1
        return kb

    def _match_models(self) -> None:
        """Label every instance that exactly one label's models recognise.

        An instance that models of two different labels both recognise stays
        unlabeled: the robot asks rather than guess between its own models.
        """
        for i, f in enumerate(self.features):
            models = [m for m in self._carried.models if m.feature == f.name]
            if not models:
                continue
            for k, proto in enumerate(self._protos[i]):
                if self._labels[i][k] is not None:
                    continue
                hits = list(dict.fromkeys(m.label for m in models if f.same(proto, m.value)))
                if len(hits) == 1:
                    self._labels[i][k] = hits[0]
        for combo in self._combos:
            hits = []
            for om in self._carried.objects:
                values = [om.value(f.name) for f in self.features]
                if any(v is None for v in values):
                    continue
                if all(
                    f.same(self._protos[i][combo[i]], v)
                    for i, (f, v) in enumerate(zip(self.features, values, strict=True))
                    if v is not None
                ):
                    hits.append(om.label)
            distinct = list(dict.fromkeys(hits))
            if len(distinct) == 1:
                self._object_labels[combo] = distinct[0]

    # --- sizes and masks ----------------------------------------------------

    @property
    def m(self) -> int:
        """|S|: the number of objects in the scene."""
        return len(self.ids)

    @property
    def n(self) -> int:
        """The number of feature types."""
        return len(self.features)

    def _refresh(self) -> None:
        if self._cache_version == self.version:
            return
        for i in range(self.n):
            known = np.array([lab is not None for lab in self._labels[i]], dtype=bool)
            self._labeled[i] = known[self.instances[i]] if known.size else False
        ls = self._labeled.all(axis=0) if self.n else np.zeros(self.m, dtype=bool)
        for combo in self._object_labels:
            ls[self._combos[combo]] = True
        self._ls = ls
        self._cache_version = self.version

    def labeled_mask(self) -> np.ndarray:
        """(n, m) bool: object j's i-th feature is labeled (read-only view)."""
        self._refresh()
        view = self._labeled.view()
        view.flags.writeable = False
        return view

    def ls_mask(self) -> np.ndarray:
        """(m,) bool: object j is in LS (read-only view)."""
        self._refresh()
        view = self._ls.view()
        view.flags.writeable = False
        return view

    def lf_counts(self) -> tuple[int, ...]:
        """|LF_i| for every feature: the objects whose i-th feature is labeled."""
        self._refresh()
        return tuple(int(c) for c in self._labeled.sum(axis=1))

    def ls_count(self) -> int:
        """|LS|."""
        self._refresh()
        return int(self._ls.sum())

    @property
    def percent(self) -> float:
        """SPEC's knowledge %: 100 * (|LS| + sum_i |LF_i|) / ((n + 1) * m)."""
        if self.m == 0:
            return 100.0
        return 100.0 * (self.ls_count() + sum(self.lf_counts())) / ((self.n + 1) * self.m)

    @property
    def complete(self) -> bool:
        """LS = S."""
        return self.ls_count() == self.m

    @property
    def labeled_objects(self) -> tuple[int, ...]:
        """Ids of the objects in LS, in scene order."""
        ls = self.ls_mask()
        return tuple(self.ids[j] for j in np.flatnonzero(ls))

    @property
    def unlabeled_objects(self) -> tuple[int, ...]:
        """Ids of the objects in US, in scene order."""
        ls = self.ls_mask()
        return tuple(self.ids[j] for j in np.flatnonzero(~ls))

    # --- geometry -------------------------------------------------------------

    def _geo(self) -> tuple[np.ndarray, tuple[tuple[int, str, int], ...]]:
        if self._geometry is None:
            from curiobot.scenes import relations as rel

            regions = rel.regions(self.xy, self.scene.width, self.scene.height)
            triples = tuple(rel.relations(self.xy)) if self.m else ()
            self._geometry = (np.asarray(regions, dtype=np.int64), triples)
        return self._geometry

    @property
    def regions(self) -> np.ndarray:
        """Global-context cell (row * 3 + col) of every object, by index."""
        return self._geo()[0]

    @property
    def relations(self) -> tuple[tuple[int, str, int], ...]:
        """Index triples (a, REL, b), read "object a is REL of object b", between neighbours."""
        return self._geo()[1]

    # --- reading labels ---------------------------------------------------------

    def index_of(self, obj_id: int) -> int:
        try:
            return self._index[obj_id]
        except (KeyError, TypeError):
            raise KnowledgeError(f"the scene has no object with id {obj_id!r}") from None

    def feature_index(self, feature: str | FeatureType) -> int:
        name = feature.name if isinstance(feature, FeatureType) else feature
        for i, f in enumerate(self.features):
            if f.name == name:
                return i
        raise KnowledgeError(
            f"unknown feature {name!r} (known: {', '.join(f.name for f in self.features)})"
        )

    def instance_label(self, feature: int, instance: int) -> str | None:
        return self._labels[feature][instance]

    def instance_labels(self, feature: int) -> tuple[str | None, ...]:
        return tuple(self._labels[feature])

    def object_label_items(self) -> tuple[tuple[Combo, str], ...]:
        """Non-compositional object labels, keyed by their combination of instances."""
        return tuple(self._object_labels.items())

    def combo_members(self, combo: Combo) -> np.ndarray:
        return self._combos[combo]

    def combo_of(self, index: int) -> Combo:
        return self._combo_of[index]

    def feature_label_at(self, i: int, j: int) -> str | None:
        """The label of feature i of the object at index j (`feature_label` by indices)."""
        return self._labels[i][int(self.instances[i, j])]

    def _label_at(self, j: int) -> str | None:
        given = self._object_labels.get(self._combo_of[j])
        if given is not None:
            return given
        labels = [self.feature_label_at(i, j) for i in range(self.n)]
        if any(lab is None for lab in labels):
            return None
        return compose(self.features, [lab or "" for lab in labels])

    def label_of(self, obj_id: int) -> str | None:
        """The object label of an object, or None while it is in US."""
        return self._label_at(self.index_of(obj_id))

    def noncompositional_label_at(self, index: int) -> str | None:
        """The human-given object label of the object at an index, if any."""
        return self._object_labels.get(self._combo_of[index])

    def feature_label(self, obj_id: int, feature: str | FeatureType) -> str | None:
        """The label of one feature of an object, or None while it is unlabeled."""
        return self.feature_label_at(self.feature_index(feature), self.index_of(obj_id))

    def known_labels(self) -> tuple[str, ...]:
        """Every label the robot knows, here or in its models, sorted (for Tab completion)."""
        out: set[str] = set()
        for labels in self._labels:
            out.update(lab for lab in labels if lab is not None)
        out.update(self._object_labels.values())
        out.update(m.label for m in self._carried.models)
        out.update(o.label for o in self._carried.objects)
        for j in np.flatnonzero(self.ls_mask()):
            label = self._label_at(int(j))
            if label is not None:
                out.add(label)
        return tuple(sorted(out))

    def initial_summary(self) -> dict[str, list[str]]:
        """Labels known at the start, white and black left out (batch's `initial`)."""
        return {key: list(values) for key, values in self._initial.items()}

    @property
    def conflicts(self) -> tuple[Conflict, ...]:
        return tuple(self._conflicts)

    def memory(self) -> Memory:
        """Learned models to carry into the next scene: carried ones plus this scene's."""
        models = list(self._carried.models)
        for i, f in enumerate(self.features):
            for k, label in enumerate(self._labels[i]):
                if label is None:
                    continue
                proto = self._protos[i][k]
                if any(
                    m.feature == f.name and m.label == label and f.same(proto, m.value)
                    for m in models
                ):
                    continue
                models.append(Model(f.name, label, proto))
        objects = list(self._carried.objects)
        for combo, label in self._object_labels.items():
            values = tuple((f.name, self._protos[i][combo[i]]) for i, f in enumerate(self.features))
            known = any(
                o.label == label
                and all(
                    (v := o.value(f.name)) is not None and f.same(v, self._protos[i][combo[i]])
                    for i, f in enumerate(self.features)
                )
                for o in objects
            )
            if not known:
                objects.append(ObjectModel(label, values))
        return Memory(tuple(models), tuple(objects))

    # --- updates ----------------------------------------------------------------

    def _snapshot(self) -> _Snapshot:
        return _Snapshot(
            labels=tuple(tuple(ls) for ls in self._labels),
            object_labels=tuple(self._object_labels.items()),
            conflicts=tuple(self._conflicts),
            carried=self._carried,
        )

    def _restore(self, snap: _Snapshot) -> None:
        self._labels = [list(ls) for ls in snap.labels]
        self._object_labels = dict(snap.object_labels)
        self._conflicts = list(snap.conflicts)
        self._carried = snap.carried
        self.version += 1

    def _known_counts(self) -> np.ndarray:
        """Per object, how many labels (features and object label) it has."""
        self._refresh()
        return self._labeled.sum(axis=0) + self._ls

    def apply(self, obj_id: int, answer: Answer) -> Update:
        """Apply an answer about an object, with propagation; see the module's policy."""
        return self._apply(self.index_of(obj_id), answer)

    def _apply(self, j: int, answer: Answer) -> Update:
        for name, _ in answer.features:
            self.feature_index(name)  # unknown feature names fail before any change
        before_pct = self.percent
        before = self._known_counts().copy()
        snap = self._snapshot()
        learned: list[tuple[str, str]] = []
        conflicts: list[Conflict] = []
        oid = self.ids[j]
        for i, f in enumerate(self.features):
            given = answer.get(f.name)
            if given is None:
                continue
            k = int(self.instances[i, j])
            known = self._labels[i][k]
            if known is None:
                self._labels[i][k] = given
                learned.append((f.name, given))
            elif known != given:
                conflicts.append(Conflict(oid, f.name, known, given))
        if answer.object is not None and not self._is_composition(answer):
            combo = self._combo_of[j]
            current = self._object_labels.get(combo)
            if current is None:
                labels = [self.feature_label_at(i, j) for i in range(self.n)]
                if all(lab is not None for lab in labels):
                    current = compose(self.features, [lab or "" for lab in labels])
            if current is None:
                self._object_labels[combo] = answer.object
                learned.append((OBJECT, answer.object))
            elif current != answer.object:
                conflicts.append(Conflict(oid, OBJECT, current, answer.object))
        if learned:
            self.version += 1
        if learned or conflicts:
            self._history.append(snap)
            self._conflicts.extend(conflicts)
        after = self._known_counts()
        gained = after > before
        was_labeled = self._was_in_ls(snap, j)
        label = self._label_at(j)
        return Update(
            target=oid,
            learned=tuple(learned),
            object_label=label if label is not None and not was_labeled else None,
            propagated=int(gained.sum() - gained[j]),
            conflicts=tuple(conflicts),
            before=before_pct,
            after=self.percent,
        )

    def _was_in_ls(self, snap: _Snapshot, j: int) -> bool:
        combo = self._combo_of[j]
        if any(c == combo for c, _ in snap.object_labels):
            return True
        return all(snap.labels[i][combo[i]] is not None for i in range(self.n))

    def _is_composition(self, answer: Answer) -> bool:
        given = [answer.get(f.name) for f in self.features]
        if any(g is None for g in given):
            return False
        return compose(self.features, [g or "" for g in given]) == answer.object

    @contextmanager
    def step(self) -> Iterator[None]:
        """Make every change inside one undo step: a reply that teaches its target and
        relabels another object is taken back whole by one `undo`."""
        depth = len(self._history)
        try:
            yield
        finally:
            del self._history[depth + 1 :]

    @property
    def can_undo(self) -> bool:
        return bool(self._history)

    def undo(self) -> bool:
        """Undo the last update or forget; False when there is nothing to undo."""
        if not self._history:
            return False
        self._restore(self._history.pop())
        return True

    def relabel(self, feature: str | FeatureType, instance: int, label: str) -> str | None:
        """Give one feature instance a new label; every other instance keeps its own.

        This is how a policy overrules a label that later answers outvote (batch
        mode's noise policy), which `apply` never does: an answer that conflicts
        with a held label is only recorded. Undoable like an update. Returns the
        label it replaced (None when the instance was unlabeled).
        """
        i = self.feature_index(feature)
        if not 0 <= instance < len(self._labels[i]):
            raise KnowledgeError(f"the scene has no {self.features[i].name} instance {instance}")
        name = " ".join(str(label).lower().split())
        if not name:
            raise KnowledgeError("a label cannot be empty")
        old = self._labels[i][instance]
        if old == name:
            return old
        self._history.append(self._snapshot())
        self._labels[i][instance] = name
        self.version += 1
        return old

    def forget_refusal(self, label: str) -> str | None:
        """Why `forget(label)` would refuse: "preknown", "composed" or "unknown"; None if it won't.

        The preknown labels (white and black) are the robot's from the start,
        not taught, so they cannot be forgotten; a compositional label ("red
        circle") is its features' labels, which are what can be forgotten.
        """
        name = " ".join(str(label).lower().split())
        if any(name in f.preknown for f in self.features):
            return "preknown"
        if any(name in labels for labels in self._labels) or name in self._object_labels.values():
            return None
        if any(m.label == name for m in self._carried.models) or any(
            o.label == name for o in self._carried.objects
        ):
            return None
        return "composed" if self._composition_parts(name) else "unknown"

    def composition_parts(self, label: str) -> tuple[str, ...]:
        """The feature labels a compositional label is made of here; () if it is not one."""
        return self._composition_parts(" ".join(str(label).lower().split()))

    def forget(self, label: str) -> int:
        """Forget one label everywhere: its instances, object labels and models.

        Returns how many instances (and object-label combinations) it unlabels;
        a label known only through models returns 0. A label the robot does not
        know, a compositional object label, or a preknown label (white, black)
        is a KnowledgeError, and nothing changes.
        """
        name = " ".join(str(label).lower().split())
        if self.forget_refusal(name) == "preknown":
            raise KnowledgeError(f"{name!r} is known from the start and cannot be forgotten")
        snap = self._snapshot()
        count = 0
        for labels in self._labels:
            for k, lab in enumerate(labels):
                if lab == name:
                    labels[k] = None
                    count += 1
        for combo in [c for c, lab in self._object_labels.items() if lab == name]:
            del self._object_labels[combo]
            count += 1
        models = tuple(m for m in self._carried.models if m.label != name)
        objects = tuple(o for o in self._carried.objects if o.label != name)
        dropped = len(models) != len(self._carried.models) or len(objects) != len(
            self._carried.objects
        )
        if not count and not dropped:
            composed = self._composition_parts(name)
            if composed:
                parts = " and ".join(repr(p) for p in composed)
                raise KnowledgeError(f"{name!r} is made of {parts}; forget one of those instead")
            raise KnowledgeError(f"the robot does not know the label {name!r}")
        self._carried = Memory(models, objects)
        self._history.append(snap)
        if count:
            self.version += 1
        return count

    def _composition_parts(self, name: str) -> tuple[str, ...]:
        for j in range(self.m):
            if self._object_labels.get(self._combo_of[j]) is None and self._label_at(j) == name:
                return tuple(self.feature_label_at(i, j) or "" for i in range(self.n))
        return ()


def _split_items(knows: str | None) -> list[str]:
    if knows is None:
        return []
    items = [" ".join(part.lower().split()) for part in knows.split(",")]
    return [item for item in items if item]


def _medoid(values: Sequence[Value]) -> Value:
    """The member value closest to the mean: a prototype that is a real measurement."""
    arr = np.asarray(values, dtype=float)
    if len(arr) == 1:
        return tuple(float(v) for v in arr[0])
    mean = arr.mean(axis=0)
    best = int(np.argmin(((arr - mean) ** 2).sum(axis=1)))
    return tuple(float(v) for v in arr[best])
