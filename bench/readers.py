"""Evidence for the human reading's thresholds: completion, and a stress panel of readers.

Runs the human reading on generated scenes (proposed and cover, the panel
oracle answering, structured replies), and reads every question it asked with
a stress panel of 32 person models (chat/sim/readers.py) with parameters of their
own. It prints, per size and strategy, the runs completed and questions per
lower bound, then how many asked questions some reader of the stress panel
would take to mean another object (or no single object), with examples.

Thresholds are core.readings.geometry.Thresholds fields, as JSON:

    python bench/readers.py --scenes 40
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
from curiobot.core.readings.geometry import DEFAULT_THRESHOLDS
from curiobot.core.readings.human import HumanIndex


def stress_panel() -> tuple[PersonModel, ...]:
    """Readers that differ from the simulated human's own panel and from each other."""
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
    return tuple(panel)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--scenes", type=int, default=40, help="scenes of 12 objects (half as many of 20 and 30)"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--thresholds", default="{}", help="Thresholds fields to change, as JSON")
    args = ap.parse_args()
    th = replace(DEFAULT_THRESHOLDS, **json.loads(args.thresholds))
    # The engine builds its index by reading name; give the human reading these thresholds.
    readings._factories = lambda: {"human": functools.partial(HumanIndex, thresholds=th)}  # type: ignore[assignment]
    stress = stress_panel()
    config = BatchConfig(strategies=("proposed", "cover"), semantics="human", structured=True)
    sizes = ((12, args.scenes), (20, args.scenes // 2), (30, args.scenes // 2))
    results = defaultdict(list)
    asked = 0
    misread: list[str] = []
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
                    if wrong:
                        misread.append(
                            f"{m} objects, seed {seed}: {query.text} ({len(wrong)} readers)"
                        )
    print(f"thresholds: {th}")
    print(f"{'N':>3} {'strategy':>9} {'complete':>9} {'q / bound':>9}")
    for (m, strategy), runs in sorted(results.items()):
        done = [r for r in runs if r.complete]
        ratios = [r.questions / r.lower_bound for r in done if r.lower_bound]
        ratio = statistics.mean(ratios) if ratios else float("nan")
        print(f"{m:>3} {strategy:>9} {len(done):>4}/{len(runs):<4} {ratio:>9.3f}")
    print(f"questions asked: {asked}; read otherwise by some stress reader: {len(misread)}")
    for line in misread[:10]:
        print("  " + line)
    print(f"{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
