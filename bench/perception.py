"""Benchmark: median time to perceive pictures.

Prints medians over repeated runs (no assertions; speed is reported, not tested):
perceiving a 30-object 640x480 render (target <= 20 ms on the 2-core CI
machine) and a 60-object 1920x1080 render (target <= 150 ms), plus rendering,
100 and 300 objects at 1280x960, and foreign pictures (tests/foreign).

    python bench/perception.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.perception import perceive
from curiobot.scenes.render import render

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "foreign"))


def median_ms(fn: Callable[[], object], repeat: int) -> str:
    """Median wall-clock and process-CPU milliseconds of `fn`, formatted.

    CPU time is printed too because a shared machine's load inflates wall time.
    """
    fn()  # warm caches and lazy imports
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append((time.perf_counter() - w0) * 1000.0)
        cpu.append((time.process_time() - c0) * 1000.0)
    return f"{statistics.median(wall):7.2f} ms (cpu {statistics.median(cpu):7.2f} ms)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30, help="timed runs per figure")
    args = parser.parse_args()
    few = max(5, args.repeat // 3)

    scene = scene_for_seed(30, 0)
    image = render(scene)
    print(f"render   30 objects   640x480  : {median_ms(lambda: render(scene), args.repeat)}")
    print(
        f"perceive 30 objects   640x480  : {median_ms(lambda: perceive(image), args.repeat)}"
        "  (target 20 ms)"
    )
    hd = render(scene_for_seed(60, 0, width=1920, height=1080))
    print(
        f"perceive 60 objects  1920x1080 : {median_ms(lambda: perceive(hd), few)}  (target 150 ms)"
    )
    for m in (100, 300):
        big = render(scene_for_seed(m, 0, width=1280, height=960))
        print(
            f"perceive {m:3d} objects 1280x960  : {median_ms(lambda big=big: perceive(big), few)}"
        )
    import foreign_drawer

    for condition in ("clean", "noise", "gradient", "large"):
        pic = foreign_drawer.draw(condition, 0).image
        label = f"{len(foreign_drawer.draw(condition, 0).objects)} objects"
        ms = median_ms(lambda pic=pic: perceive(pic), few)
        print(f"perceive foreign {condition:9s} ({label}) : {ms}")


if __name__ == "__main__":
    main()
