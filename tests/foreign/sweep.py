"""The foreign-picture measurement: how many pictures per condition perception gets perfect.

    python tests/foreign/sweep.py [--drawer first|second|third] [--scenes N] [--large N]
                                  [--first S] [--show K] [--conditions a,b]

Draws N pictures per condition (seeds S..S+N-1; the 1920 x 1080 condition
draws --large of them, as each holds 60 objects) with one of three independent
drawers (foreign_drawer.py, the first; second_drawer.py and third_drawer.py,
each written later by someone who had seen neither perception nor the other
drawers), perceives each, and prints a table of perfect pictures per
condition (every object found, nothing extra, instances exactly as the drawn
colors and classes), with the most common problems.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import foreign_drawer
import second_drawer
import third_drawer
from foreign_score import judge

DRAWERS = {"first": foreign_drawer, "second": second_drawer, "third": third_drawer}


def _kind(problem: str) -> str:
    """A problem without its numbers, for counting."""
    return problem.split(" (")[0].split(" at ")[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=100, help="pictures per condition")
    parser.add_argument("--large", type=int, default=40, help="pictures of 1920 x 1080")
    parser.add_argument("--first", type=int, default=0, help="first seed")
    parser.add_argument("--show", type=int, default=2, help="problems to list per condition")
    parser.add_argument("--drawer", choices=DRAWERS, default="first", help="which drawer")
    parser.add_argument("--conditions", default=None, help="comma-separated (default: all)")
    args = parser.parse_args()
    drawer = DRAWERS[args.drawer]
    conditions = drawer.CONDITIONS
    print(f"{'condition':12s} {'perfect':>9s} {'share':>7s}  what   (most common problems)")
    for condition in (args.conditions or ",".join(conditions)).split(","):
        n = args.large if condition == "large" else args.scenes
        t0 = time.perf_counter()
        perfect = 0
        kinds: Counter[str] = Counter()
        for seed in range(args.first, args.first + n):
            problems = judge(drawer.draw(condition, seed))
            perfect += not problems
            kinds.update(_kind(p) for p in problems)
        common = "; ".join(f"{k} x{v}" for k, v in kinds.most_common(args.show))
        print(
            f"{condition:12s} {perfect:4d}/{n:<4d} {100 * perfect / n:6.1f}%  "
            f"{conditions[condition]}" + (f"   ({common})" if common else ""),
            f"[{time.perf_counter() - t0:.0f} s]",
            flush=True,
        )


if __name__ == "__main__":
    main()
