"""The oracle and core agree on x, the number of objects a question matches.

They are two separate implementations of SPEC's semantics: core counts on the
robot's perceived instances and known labels, the oracle reads the question's
text against ground truth. With correct labels and perception the two counts
must be equal for every question; a disagreement is a bug in one of them.
"""

from __future__ import annotations

import numpy as np

from curiobot.chat.batch.config import SceneTask
from curiobot.chat.batch.runner import PreparedScene, initial_objects, prepare
from curiobot.chat.sim.oracle import Oracle
from curiobot.core.answer import Answer
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.readings.paper import CandidateIndex
from curiobot.scenes.generator import scene_for_seed

#: Candidates checked per knowledge state (sampled, seeded), and states per scene.
PER_STATE = 300
STATES = 4


def extended(m: int, seed: int) -> PreparedScene:
    """A scene in the extended palette (purple, cyan, ...), perceived from its pixels."""
    return prepare(SceneTask("random", m, seed), scene_for_seed(m, seed, palette="extended"))


def check_scene(prepared: PreparedScene, rng: np.random.Generator) -> tuple[int, list[str]]:
    kb = KnowledgeBase.from_scene(prepared.perceived, known_objects=initial_objects(prepared, 4))
    oracle = Oracle(prepared.truth, np.random.default_rng(0))
    checked, problems = 0, []
    for _ in range(STATES):
        index = CandidateIndex(kb, max_level=3)
        rows, types = index.candidate_rows()
        pick = rng.choice(len(rows), size=min(PER_STATE, len(rows)), replace=False)
        for k in pick:
            query = index.query(int(rows[k]), int(types[k]))
            reading = oracle.read(query.text)
            checked += 1
            truth_target = prepared.to_truth[query.target]
            if len(reading.matches) != query.matches or truth_target not in reading.matches:
                problems.append(
                    f"{query.text!r}: core x={query.matches}, oracle {reading.matches}, "
                    f"target {truth_target}"
                )
            assert reading.type == query.type
        # Learn one more object truthfully, so that later states have richer context.
        unlabeled = kb.unlabeled_objects
        if not unlabeled:
            break
        pid = unlabeled[int(rng.integers(len(unlabeled)))]
        t = prepared.truth.object(prepared.to_truth[pid])
        kb.apply(pid, Answer.of(color=t.color, shape=t.shape))
    return checked, problems


def test_oracle_and_core_agree_on_matches() -> None:
    rng = np.random.default_rng(6)
    scenes = [prepare(SceneTask("random", m, seed)) for m in (12, 20, 30) for seed in (3, 11)]
    scenes += [extended(20, 5), extended(30, 8)]
    checked, problems = 0, []
    for prepared in scenes:
        n, bad = check_scene(prepared, rng)
        checked += n
        problems += bad
    assert checked >= 5000
    assert not problems, f"{len(problems)} of {checked} disagree, e.g. {problems[:3]}"
