"""What a batch runs: its settings, and the list of scenes to run them on.

A `BatchConfig` is everything that shapes the results; how the work is spread
(processes) and where files go are not part of it, so that results.json
(which records the config) is the same for any --jobs and any --out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from curiobot.chat.errors import UsageError
from curiobot.core.strategies import PAPER_STRATEGIES

#: Strategies of our own (core/ours.py), added by `--strategies all`.
OUR_STRATEGIES: tuple[str, ...] = ("cover",)

#: The default size of the random initial subset (Sec. 4.2: "a subset of each scene's objects").
DEFAULT_INITIAL = 4

#: The most scenes one batch plans (all sizes together), checked before the list of
#: scenes is built: the documented 10,000-scene sweep is 1% of it, and a results.json
#: that plans 10^9 scenes is refused instead of planned.
MAX_PLAN_SCENES = 1_000_000

#: The features a batch learns without --features: the paper's two.
PAPER_FEATURES: tuple[str, ...] = ("color", "shape")


@dataclass(frozen=True, slots=True)
class SceneTask:
    """One scene of a batch; every strategy runs on it.

    `scene` is "random" for a generated scene (`scene_for_seed(objects, seed)`)
    or a bundled scene's name, whose `seed` then seeds only the initial subset,
    the oracle and the tie-breaks.
    """

    scene: str
    objects: int
    seed: int


@dataclass(frozen=True, slots=True)
class BatchConfig:
    """Everything that decides a batch's results (never where or how fast it runs).

    `initial` is the number of scene objects the robot knows at the start
    (drawn from the scene seed) and is used when `knows` is None; `knows` is
    the chat's string form ("pink star, green arrow, ...", "" for nothing).
    """

    strategies: tuple[str, ...] = PAPER_STRATEGIES
    initial: int = DEFAULT_INITIAL
    knows: str | None = None
    structured: bool = False
    noise: float = 0.0
    dont_know: float = 0.0
    guess_ambiguous: bool = False
    reask: bool = False
    max_level: int = 3
    verify: bool = False
    #: The reading of context (core.readings): "paper" reproduces the paper.
    semantics: str = "paper"
    #: The simulated human reads with a panel of person models (chat.sim.readers)
    #: instead of the paper's reading alone; None: with the human reading only.
    panel: bool | None = None
    #: The features the robot learns (core.features.FEATURES); size too with "size".
    features: tuple[str, ...] = PAPER_FEATURES
    #: When no clear question is left (or after a second "which one?" about one
    #: object), the robot marks the object and the simulated human answers about it.
    point: bool = False

    @property
    def uses_panel(self) -> bool:
        return self.semantics == "human" if self.panel is None else self.panel

    def to_json(self) -> dict[str, Any]:
        doc = asdict(self)
        doc["strategies"] = list(self.strategies)
        doc["panel"] = self.uses_panel
        # The paper's two features are left unsaid, so that results.json of a
        # two-feature batch is the file it always was.
        if self.features == PAPER_FEATURES:
            del doc["features"]
        else:
            doc["features"] = list(self.features)
        # Likewise a batch that never points writes no "point".
        if not self.point:
            del doc["point"]
        return doc


def check_plan(sizes: Sequence[int], scenes: int) -> None:
    """Refuse a plan of more than MAX_PLAN_SCENES scenes before its list is built."""
    planned = len(sizes) * max(scenes, 0)
    if planned > MAX_PLAN_SCENES:
        raise UsageError(
            f"the batch plans {planned:,} scenes ({scenes:,} of each of {len(sizes)} sizes); "
            f"at most {MAX_PLAN_SCENES:,} are run"
        )


def random_tasks(sizes: Sequence[int], scenes: int, seed: int) -> list[SceneTask]:
    """SPEC: scene seeds S, S+1, ..., S+K-1 for every size."""
    check_plan(sizes, scenes)
    return [SceneTask("random", m, seed + k) for m in sizes for k in range(scenes)]


def bundled_tasks(seed: int, sizes: Sequence[int] | None = None) -> list[SceneTask]:
    """The three bundled scenes (optionally only those of the given sizes), with seed S."""
    from curiobot.scenes.bundled import BUNDLED, load_bundled

    tasks = []
    for name in BUNDLED:
        m = len(load_bundled(name).objects)
        if sizes is None or m in sizes:
            tasks.append(SceneTask(name, m, seed))
    return tasks
