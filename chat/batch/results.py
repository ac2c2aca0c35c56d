"""One run's outcome, and the files a batch writes (results.json, results.csv, timings.json).

results.json is the reproducible record of a batch: it holds no timings and no
paths, and runs are sorted by (objects, scene, scene_seed, strategy order), so
that the same seed gives a byte-identical file for any number of processes.
Timings go to timings.json, which is expected to differ between runs.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from curiobot.scenes.jsonfile import Fields, JsonError, as_int, as_number, read_json, shown

#: results.json layout version; bump when a key changes meaning.
RESULTS_VERSION = 1

#: The largest results.json (or runs.jsonl) read: 10,000 scenes of four strategies take
#: about 40 MB.
MAX_RESULTS_BYTES = 2**31
#: The largest count a run may hold (questions, bounds, objects): far above any real
#: batch, and small enough that every statistic stays a finite float.
MAX_COUNT = 10**9

#: Decimals kept for knowledge percentages, so that floating-point noise never
#: reaches the file (the values themselves are deterministic).
CURVE_DECIMALS = 4


@dataclass(frozen=True, slots=True)
class InitialKnowledge:
    """The labels known at the start, white and black left out (SPEC section 3).

    `colors`, `shapes` and `objects` are SPEC's; `others` holds the labels of
    further features ("sizes"), which results.json lists only when there are
    such features.
    """

    colors: tuple[str, ...]
    shapes: tuple[str, ...]
    objects: tuple[str, ...]
    others: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @classmethod
    def from_summary(cls, summary: Mapping[str, Iterable[str]]) -> InitialKnowledge:
        own = ("colors", "shapes", "objects")
        return cls(
            colors=tuple(summary.get("colors", ())),
            shapes=tuple(summary.get("shapes", ())),
            objects=tuple(summary.get("objects", ())),
            others=tuple((k, tuple(v)) for k, v in summary.items() if k not in own),
        )

    def to_json(self) -> dict[str, list[str]]:
        doc = {"colors": list(self.colors), "shapes": list(self.shapes)}
        doc |= {key: list(labels) for key, labels in self.others}
        return doc | {"objects": list(self.objects)}


@dataclass(frozen=True, slots=True)
class RunResult:
    """One (scene, strategy) conversation, as results.json records it.

    `questions` counts every question posed (failed ones included); `ambiguous`
    those answered "which one?"; `lower_bound` is SPEC's bound for the robot's
    initial knowledge; `wrong_labels` counts objects whose final labels
    disagree with ground truth (see `chat.batch.runner.wrong_labels`);
    `curve` is knowledge % after each question, starting with the initial value.
    `unusable` counts replies the robot could not use (0 in --structured mode,
    so any NLU miss shows as a difference between the two modes).
    """

    scene: str
    scene_seed: int
    objects: int
    strategy: str
    initial: InitialKnowledge
    questions: int
    ambiguous: int
    dont_know: int
    complete: bool
    stop_reason: str
    lower_bound: int
    wrong_labels: int
    conflicts: int
    unusable: int
    curve: tuple[float, ...]
    #: With --verify (chat.batch.verify): confirmation questions posed (included in
    #: `questions`), instances relabeled by a majority, labels left unconfirmed.
    verifications: int = 0
    relabeled: int = 0
    unverified: int = 0
    #: Human reading only (None otherwise, and left out of results.json): the truth
    #: ids of the objects still unlabeled at the end that no clear question could
    #: name, and the lower bound over the objects some clear question can name.
    indescribable: tuple[int, ...] | None = None
    describable_bound: int | None = None
    #: With --point only (None otherwise, and left out of results.json): questions
    #: asked about an object the robot marked in the picture, words having failed.
    pointed: int | None = None

    @property
    def ratio(self) -> float | None:
        """questions / lower bound, for complete runs with a positive bound."""
        if not self.complete or self.lower_bound <= 0:
            return None
        return self.questions / self.lower_bound

    @property
    def unambiguous(self) -> int:
        return self.questions - self.ambiguous

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "scene": self.scene,
            "scene_seed": self.scene_seed,
            "objects": self.objects,
            "strategy": self.strategy,
            "initial": self.initial.to_json(),
            "questions": self.questions,
            "ambiguous": self.ambiguous,
            "dont_know": self.dont_know,
            "complete": self.complete,
            "stop_reason": self.stop_reason,
            "lower_bound": self.lower_bound,
            "wrong_labels": self.wrong_labels,
            "conflicts": self.conflicts,
            "unusable": self.unusable,
            "verifications": self.verifications,
            "relabeled": self.relabeled,
            "unverified": self.unverified,
        }
        if self.indescribable is not None:
            doc["indescribable"] = list(self.indescribable)
            doc["describable_bound"] = self.describable_bound
        if self.pointed is not None:
            doc["pointed"] = self.pointed
        doc["curve"] = [round(v, CURVE_DECIMALS) for v in self.curve]
        return doc

    @classmethod
    def from_json(cls, doc: Any, where: str = "run") -> RunResult:
        """A run of results.json or runs.jsonl, each key's type checked.

        A wrong type or a value out of range is a JsonError naming the key
        under `where` ("runs[3].scene_seed must be a whole number ...").
        """
        f = Fields(doc, where)
        count = {"minimum": 0, "maximum": MAX_COUNT}
        initial = f.object("initial")
        indescribable = f.array("indescribable", None, optional=True)
        return cls(
            scene=f.text("scene"),
            scene_seed=f.integer("scene_seed", minimum=0),
            objects=f.integer("objects", minimum=0, maximum=MAX_COUNT),
            strategy=f.text("strategy"),
            initial=InitialKnowledge.from_summary({key: initial.texts(key) for key in initial.doc}),
            questions=f.integer("questions", **count),
            ambiguous=f.integer("ambiguous", **count),
            dont_know=f.integer("dont_know", 0, **count),
            complete=f.flag("complete"),
            stop_reason=f.text("stop_reason", ""),
            lower_bound=f.integer("lower_bound", **count),
            wrong_labels=f.integer("wrong_labels", **count),
            conflicts=f.integer("conflicts", 0, **count),
            unusable=f.integer("unusable", 0, **count),
            curve=tuple(as_number(v, path, minimum=0, maximum=100) for path, v in f.items("curve")),
            verifications=f.integer("verifications", 0, **count),
            relabeled=f.integer("relabeled", 0, **count),
            unverified=f.integer("unverified", 0, **count),
            indescribable=None
            if indescribable is None
            else tuple(as_int(v, path, minimum=0) for path, v in f.items("indescribable")),
            describable_bound=f.integer("describable_bound", None, optional=True, **count),
            pointed=f.integer("pointed", None, optional=True, **count),
        )


def sort_runs(runs: Iterable[RunResult], strategies: Sequence[str]) -> list[RunResult]:
    """The canonical order of results.json: size, scene, seed, then the strategies as asked."""
    order = {name: i for i, name in enumerate(strategies)}
    return sorted(
        runs,
        key=lambda r: (r.objects, r.scene, r.scene_seed, order.get(r.strategy, len(order))),
    )


def results_document(runs: Sequence[RunResult], settings: Mapping[str, Any]) -> dict[str, Any]:
    """results.json as a document: the settings that shaped the batch, then the runs."""
    return {
        "version": RESULTS_VERSION,
        "settings": dict(settings),
        "runs": [r.to_json() for r in runs],
    }


def write_results_json(path: Path, runs: Sequence[RunResult], settings: Mapping[str, Any]) -> None:
    text = json.dumps(results_document(runs, settings), indent=1, sort_keys=False) + "\n"
    path.write_text(text, encoding="utf-8")


def load_results(path: Path) -> list[RunResult]:
    """Read back the runs of a results.json (for re-plotting and the docs).

    The one reader of results.json: bounded and typed (`results_from_json`);
    a file that is not one is a JsonError or an OSError for the caller to word.
    """
    return results_from_json(read_json(path, MAX_RESULTS_BYTES))[1]


def results_from_json(doc: Any) -> tuple[dict[str, Any], list[RunResult]]:
    """A decoded results.json: its settings (checked) and its runs; JsonError names the key."""
    f = Fields(doc)
    version = f.raw("version")
    if version != RESULTS_VERSION:
        raise JsonError(f"version must be {RESULTS_VERSION}, got {shown(version)}")
    settings = check_settings(f.raw("settings"))
    return settings, [RunResult.from_json(r, where) for where, r in f.items("runs")]


def check_settings(doc: Any, where: str = "settings") -> dict[str, Any]:
    """A batch's settings (results.json, runs.jsonl), the keys that plan its scenes typed.

    The plan's size is checked here, before any list of scenes is built: a
    file that plans 10^9 scenes is refused, not planned.
    """
    from curiobot.chat.batch.config import MAX_PLAN_SCENES

    f = Fields(doc, where)
    scenes = f.integer("scenes", None, minimum=0, maximum=MAX_PLAN_SCENES, optional=True)
    sizes = [as_int(m, path, minimum=1, maximum=MAX_COUNT) for path, m in f.items("objects", [])]
    f.integer("seed", 0, minimum=0, optional=True)
    f.flag("bundled", False, optional=True)
    f.texts("strategies", [])
    if f.has("features"):
        f.texts("features")
    if (scenes or 0) * len(sizes) > MAX_PLAN_SCENES:
        raise JsonError(
            f"{where} plan {scenes:,} scenes of each of {len(sizes)} sizes, more than the "
            f"{MAX_PLAN_SCENES:,} a batch may run"
        )
    shards = [f.raw("shard")] if f.has("shard") else []
    paths = [f.path("shard")] if shards else []
    for path, shard in f.items("shards", []):
        shards.append(shard)
        paths.append(path)
    for path, shard in zip(paths, shards, strict=True):
        s = Fields(shard, path)
        count = s.integer("count", minimum=1, maximum=MAX_PLAN_SCENES)
        s.integer("index", minimum=1, maximum=count)
    return dict(f.doc)


#: results.csv columns: one row per run, the curve left out (it has its own length).
CSV_COLUMNS: tuple[str, ...] = (
    "scene",
    "scene_seed",
    "objects",
    "strategy",
    "questions",
    "ambiguous",
    "dont_know",
    "complete",
    "stop_reason",
    "lower_bound",
    "ratio",
    "wrong_labels",
    "conflicts",
    "unusable",
    "verifications",
    "relabeled",
    "unverified",
    "auc",
    "initial_colors",
    "initial_shapes",
    "initial_objects",
)


def write_results_csv(path: Path, runs: Sequence[RunResult]) -> None:
    from curiobot.chat.batch.stats import auc  # stats imports this module: import late

    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for r in runs:
            ratio = r.ratio
            writer.writerow(
                [
                    r.scene,
                    r.scene_seed,
                    r.objects,
                    r.strategy,
                    r.questions,
                    r.ambiguous,
                    r.dont_know,
                    int(r.complete),
                    r.stop_reason,
                    r.lower_bound,
                    "" if ratio is None else f"{ratio:.4f}",
                    r.wrong_labels,
                    r.conflicts,
                    r.unusable,
                    r.verifications,
                    r.relabeled,
                    r.unverified,
                    f"{auc(r):.4f}",
                    " ".join(r.initial.colors),
                    " ".join(r.initial.shapes),
                    "; ".join(r.initial.objects),
                ]
            )


def write_timings_json(path: Path, timings: Mapping[str, Any]) -> None:
    path.write_text(json.dumps(dict(timings), indent=1) + "\n", encoding="utf-8")
