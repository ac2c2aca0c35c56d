"""Benchmark: median time from an answer to the next chosen question, at level 3.

For each scene size it builds a synthetic perceived scene (random centroids,
random colour and shape instances from the default palette and the 15
shapes), gives the robot four objects' labels, and runs the proposed strategy
with a ground-truth answerer: a question whose context fits exactly one object
is answered, any other fails as "which one?". It times `tell` + the next `ask`
after each answer, and prints the median, plus the candidate count and the
peak traced memory of the 1,000-object run. `--semantics human` runs the
human reading (every candidate there has x = 1) with every phrase of it (orders
within rows and columns, nearness to corners, the center and edges, sizes, two
relations as filters), and reports its start-up too.

    /work/venv/bin/python bench/engine.py [--sizes 30,100,300,1000] [--scenes 3]
        [--semantics paper|human]
"""

from __future__ import annotations

import argparse
import statistics
import time
import tracemalloc
from dataclasses import replace

import numpy as np

from curiobot.core import Answer, Engine, KnowledgeBase
from curiobot.scenes.model import PerceivedObject, PerceivedScene
from curiobot.scenes.palette import DEFAULT_COLORS
from curiobot.scenes.perception import canonical_color_value, canonical_shape_descriptor
from curiobot.scenes.shapes import SHAPES


def synthetic(m: int, seed: int) -> tuple[PerceivedScene, dict[int, tuple[str, str]]]:
    """m objects on a jittered grid (no two centroids closer than the cell), random labels,
    and two sizes (areas 250 and 550 px: the human reading's size words and "the
    biggest" have something to tell apart; the paper reading never looks at areas)."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(m)))
    cell = 40.0
    width = height = int(side * cell)
    cells = rng.permutation(side * side)[:m]
    colors = [c for c in DEFAULT_COLORS if c != "black"]
    objs, truth = [], {}
    for k, c in enumerate(cells):
        color = colors[rng.integers(len(colors))]
        shape = SHAPES[rng.integers(len(SHAPES))]
        x = (c % side + 0.5 + rng.uniform(-0.3, 0.3)) * cell
        y = (c // side + 0.5 + rng.uniform(-0.3, 0.3)) * cell
        objs.append(
            PerceivedObject(
                id=k,
                x=float(x),
                y=float(y),
                color_value=canonical_color_value(color),
                shape_descriptor=canonical_shape_descriptor(shape),
                color_instance=colors.index(color),
                shape_instance=SHAPES.index(shape),
                area=400.0,
            )
        )
        truth[k] = (color, shape)
    sizes = rng.choice((250.0, 550.0), size=m)
    objs = [replace(o, area=float(a)) for o, a in zip(objs, sizes, strict=True)]
    return PerceivedScene(width, height, tuple(objs)), truth


def run(m: int, seed: int, semantics: str = "paper") -> tuple[list[float], int, int, float]:
    scene, truth = synthetic(m, seed)
    rng = np.random.default_rng(seed + 1)
    known = {
        int(k): Answer.of(color=truth[int(k)][0], shape=truth[int(k)][1])
        for k in rng.choice(m, size=4, replace=False)
    }
    kb = KnowledgeBase.from_scene(scene, known_objects=known)
    _ = kb.relations  # the scene's Delaunay graph, not the engine's: outside the timings
    t0 = time.perf_counter()
    engine = Engine(kb, "proposed", seed=seed, max_level=3, reading=semantics)
    sel = engine.ask()
    startup = time.perf_counter() - t0
    times: list[float] = []
    candidates = 0
    while sel is not None:
        candidates = max(candidates, sel.candidates)
        q = sel.query
        if q.matches == 1:
            color, shape = truth[q.target]
            labels = {"color": color, "shape": shape}
            answer = (
                Answer.of(**labels) if q.type == "object" else Answer.of(**{q.type: labels[q.type]})
            )
            t0 = time.perf_counter()
            engine.tell(answer)
            sel = engine.ask()
            times.append(time.perf_counter() - t0)
        else:
            engine.fail("ambiguous")
            sel = engine.ask()
    return times, candidates, engine.questions, startup


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="30,100,300,1000")
    ap.add_argument("--scenes", type=int, default=3)
    ap.add_argument("--semantics", choices=("paper", "human"), default="paper")
    args = ap.parse_args()
    canonical_shape_descriptor("star")  # warm perception's cache outside the timings
    print(f"reading: {args.semantics}")
    header = f"{'objects':>8} {'median ms':>10} {'p90 ms':>8} {'answers':>8} {'max cand':>9}"
    print(header + f" {'start ms':>9}")
    for m in (int(s) for s in args.sizes.split(",")):
        times: list[float] = []
        starts: list[float] = []
        cand = 0
        for seed in range(args.scenes):
            t, c, _, start = run(m, seed, args.semantics)
            times += t
            starts.append(1000 * start)
            cand = max(cand, c)
        ms = sorted(1000 * t for t in times)
        p90 = ms[int(0.9 * (len(ms) - 1))] if ms else float("nan")
        med = statistics.median(ms) if ms else float("nan")
        row = f"{m:>8} {med:>10.2f} {p90:>8.2f} {len(ms):>8} {cand:>9}"
        print(row + f" {statistics.median(starts):>9.1f}")
    if "1000" in args.sizes.split(","):
        tracemalloc.start()
        run(1000, 0, args.semantics)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        print(f"peak traced memory at 1000 objects: {peak / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
