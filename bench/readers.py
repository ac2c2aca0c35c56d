"""Evidence for the human reading's thresholds: completion, and a stress panel of readers.

Runs the human reading on generated scenes (proposed and cover, the panel
oracle answering, structured replies), and reads every question it asked with
a stress panel of 32 person models (chat/sim/readers.py) with parameters of their
own. It prints, per size and strategy, the runs completed and questions per
lower bound, then how many asked questions some reader of the stress panel
would take to mean another object (or no single object), with examples.

Thresholds are core.readings.geometry.Thresholds fields, as JSON:

    python bench/readers.py --scenes 40
    python bench/readers.py --scenes 100 --every-size     # the batch's 100 scenes per size
    python bench/readers.py --scenes 40 --thresholds '{"distance_ratio": 1.6}'
"""

from __future__ import annotations

import argparse
import functools
import itertools
import json
import statistics
import time
from collections import defaultdict
from dataclasses import replace

import numpy as np

import curiobot.core.readings as readings
from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.runner import play, prepare
from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import GradedReader, NearestReader, PaperReader, PersonModel
from curiobot.core.queries import Query
from curiobot.core.readings.geometry import DEFAULT_THRESHOLDS
from curiobot.core.readings.human import HumanIndex


def stress_panel() -> tuple[PersonModel, ...]:
    """Readers that differ from the simulated human's own panel and from each other.

    Beyond the 32 readers of directions, regions and orders: nearest readers
    that measure the distance to a corner city-block or by the larger offset
    ("most in the corner"), by centres and by outlines, and nearest and graded
    readers that judge "the biggest" by extent (circumradius) instead of area.
    """
    panel: list[PersonModel] = [PaperReader(), PaperReader(between_band=0.4)]
    for cone, diagonal, outline in itertools.product((45, 55, 60, 67.5), (35, 45), (False, True)):
        panel.append(NearestReader(cone=cone, diagonal_cone=diagonal, outline=outline))
    for power, unsure, soft in (
        (0.5, 0.8, 0.03),
        (0.5, 0.8, 0.06),
        (1.0, 0.7, 0.03),
        (1.0, 0.7, 0.06),
        (2.0, 0.7, 0.03),
        (1.0, 0.8, 0.06),
    ):
        panel.append(GradedReader(distance_power=power, unsure=unsure, region_soft=soft))
    for metric, outline in itertools.product(("city", "max"), (False, True)):
        panel.append(NearestReader(metric=metric, outline=outline))
    panel.append(NearestReader(size_by="extent"))
    panel.append(NearestReader(size_by="extent", outline=True))
    panel.append(GradedReader(size_by="extent"))
    panel.append(GradedReader(size_by="extent", distance_power=1.0, unsure=0.7, region_soft=0.06))
    return tuple(panel)


def _short(reader: PersonModel) -> str:
    """A reader's class and the parameters where it differs from its defaults."""
    default = type(reader)()
    changed = [
        f"{k}={v}" for k, v in vars(reader).items() if k != "name" and v != getattr(default, k)
    ]
    return f"{type(reader).__name__}({', '.join(changed)})"


def phrase_kind(query: Query) -> str:
    """A question's phrase kind, for the tally of misreadings by kind."""
    c = query.context
    if c.order is not None:
        d = c.order.direction
        what = (
            "size" if d in ("biggest", "smallest")
            else "corner/center" if d.endswith("corner") or d == "center"
            else "edge" if d.endswith("edge")
            else "extreme" if c.order.rank == 1 else "ordinal"
        )  # fmt: skip
        where = " in a band" if c.band is not None else " in a cell" if c.region is not None else ""
        return what + where
    if any(name == "size" for name, _ in c.self_items):
        return "size word"
    if len(c.local) == 2:
        return "two relations"
    return "other"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--scenes", type=int, default=40, help="scenes of 12 objects (half as many of 20 and 30)"
    )
    ap.add_argument(
        "--every-size", action="store_true", help="as many scenes of 20 and 30 objects as of 12"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--thresholds", default="{}", help="Thresholds fields to change, as JSON")
    ap.add_argument("--show", type=int, default=10, help="misread questions to list")
    args = ap.parse_args()
    th = replace(DEFAULT_THRESHOLDS, **json.loads(args.thresholds))
    # The engine builds its index by reading name; give the human reading these thresholds.
    readings._factories = lambda: {"human": functools.partial(HumanIndex, thresholds=th)}  # type: ignore[assignment]
    stress = stress_panel()
    config = BatchConfig(strategies=("proposed", "cover"), semantics="human", structured=True)
    rest = args.scenes if args.every_size else args.scenes // 2
    sizes = ((12, args.scenes), (20, rest), (30, rest))
    results = defaultdict(list)
    asked = 0
    misread: list[str] = []
    kinds: dict[str, int] = defaultdict(int)
    wrong_kinds: dict[str, int] = defaultdict(int)
    started = time.perf_counter()
    for m, count in sizes:
        for seed in range(args.seed, args.seed + count):
            prepared = prepare(SceneTask("random", m, seed))
            reader = Oracle(prepared.truth, np.random.default_rng(0), panel=stress)
            for strategy in config.strategies:
                played = play(prepared, strategy, config)
                results[(m, strategy)].append(played.result)
                for record in played.records:
                    asked += 1
                    query = record.selection.query
                    target = prepared.to_truth[query.target]
                    picks = reader.read(query.text).readers
                    wrong = [r for r, pick in zip(stress, picks, strict=True) if pick != (target,)]
                    kind = phrase_kind(query)
                    kinds[kind] += 1
                    if wrong:
                        wrong_kinds[kind] += 1
                        misread.append(
                            f"{m} objects, seed {seed}: {query.text} ({len(wrong)} readers: "
                            f"{', '.join(_short(r) for r in wrong[:3])})"
                        )
    print(f"thresholds: {th}")
    print(f"{'N':>3} {'strategy':>9} {'complete':>9} {'q / bound':>9}")
    for (m, strategy), runs in sorted(results.items()):
        done = [r for r in runs if r.complete]
        ratios = [r.questions / r.lower_bound for r in done if r.lower_bound]
        ratio = statistics.mean(ratios) if ratios else float("nan")
        print(f"{m:>3} {strategy:>9} {len(done):>4}/{len(runs):<4} {ratio:>9.3f}")
    print(f"questions asked: {asked}; read otherwise by some stress reader: {len(misread)}")
    for line in misread[: args.show]:
        print("  " + line)
    print("by phrase kind (asked, read otherwise):")
    for kind in sorted(kinds):
        print(f"  {kind:>24} {kinds[kind]:>5} {wrong_kinds[kind]:>4}")
    print(f"{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
