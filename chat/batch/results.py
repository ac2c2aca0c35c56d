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

#: results.json layout version; bump when a key changes meaning.
RESULTS_VERSION = 1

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
        doc["curve"] = [round(v, CURVE_DECIMALS) for v in self.curve]
        return doc

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> RunResult:
        return cls(
            scene=str(doc["scene"]),
            scene_seed=int(doc["scene_seed"]),
            objects=int(doc["objects"]),
            strategy=str(doc["strategy"]),
            initial=InitialKnowledge.from_summary(doc["initial"]),
            questions=int(doc["questions"]),
            ambiguous=int(doc["ambiguous"]),
            dont_know=int(doc.get("dont_know", 0)),
            complete=bool(doc["complete"]),
            stop_reason=str(doc.get("stop_reason", "")),
            lower_bound=int(doc["lower_bound"]),
            wrong_labels=int(doc["wrong_labels"]),
            conflicts=int(doc.get("conflicts", 0)),
            unusable=int(doc.get("unusable", 0)),
            curve=tuple(float(v) for v in doc["curve"]),
            verifications=int(doc.get("verifications", 0)),
            relabeled=int(doc.get("relabeled", 0)),
            unverified=int(doc.get("unverified", 0)),
            indescribable=None
            if doc.get("indescribable") is None
            else tuple(int(v) for v in doc["indescribable"]),
            describable_bound=None
            if doc.get("describable_bound") is None
            else int(doc["describable_bound"]),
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
    """Read back the runs of a results.json (for re-plotting and the docs)."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    return [RunResult.from_json(r) for r in doc["runs"]]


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
