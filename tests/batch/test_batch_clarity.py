"""Every question the human reading asks in batch runs is read alike by many readers.

The simulated human's panel and a stress panel with parameters of its own
(chat/sim/readers.py; bench/readers.py runs a larger one over 100 scenes per
size) must each resolve every question asked to the object the robot meant,
whatever phrase it uses: the orders within rows and columns, by size and by
nearness to a corner, the center or an edge, sizes, and relations read together.
"""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest

from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.runner import play, prepare
from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import GradedReader, NearestReader, PaperReader, PersonModel
from curiobot.core.queries import CORNERS, EDGES, SIZE_ORDERS, Query

CONFIG = BatchConfig(strategies=("proposed", "cover"), semantics="human", structured=True)


def stress() -> tuple[PersonModel, ...]:
    panel: list[PersonModel] = [PaperReader(between_band=0.4)]
    for cone, outline in itertools.product((45.0, 67.5), (False, True)):
        panel.append(NearestReader(cone=cone, diagonal_cone=45.0, outline=outline))
    panel += [NearestReader(metric=m) for m in ("city", "max")]
    panel += [NearestReader(size_by="extent"), GradedReader(size_by="extent")]
    panel += [
        GradedReader(distance_power=2.0, unsure=0.7, region_soft=0.03),
        GradedReader(distance_power=1.0, unsure=0.7, region_soft=0.06),
    ]
    return tuple(panel)


def kind_of(query: Query) -> str:
    c = query.context
    if c.order is not None:
        d = c.order.direction
        if d in SIZE_ORDERS:
            return "size"
        if d in CORNERS or d == "center":
            return "corner"
        if d in EDGES:
            return "edge"
        return "band" if c.band is not None else "order"
    if any(name == "size" for name, _ in c.self_items):
        return "size word"
    return "relations" if len(c.local) == 2 else "other"


@pytest.mark.slow
def test_every_asked_question_is_read_as_its_target_by_every_reader() -> None:
    panel = stress()
    kinds: Counter[str] = Counter()
    misread = []
    for m, seeds in ((12, range(12)), (20, range(6)), (30, range(6))):
        for seed in seeds:
            prepared = prepare(SceneTask("random", m, seed))
            reader = Oracle(prepared.truth, np.random.default_rng(0), panel=panel)
            for strategy in CONFIG.strategies:
                played = play(prepared, strategy, CONFIG)
                assert played.result.ambiguous == 0
                for record in played.records:
                    query = record.selection.query
                    kinds[kind_of(query)] += 1
                    target = prepared.to_truth[query.target]
                    picks = reader.read(query.text).readers
                    if any(pick != (target,) for pick in picks):
                        misread.append(f"{m}/{seed}: {query.text}")
    assert misread == []
    # The sample uses the new phrases, so that the check is about them too.
    assert kinds["corner"] > 0 and kinds["edge"] > 0 and kinds["band"] > 0
    assert kinds["relations"] > 0 and kinds["size"] + kinds["size word"] > 0
