"""Benchmark: median time to render and to perceive generated scenes.

Prints medians over repeated runs (no assertions; speed is reported, not tested):
rendering and perceiving a 30-object 640x480 scene (target: perceive <= 20 ms on
the 2-core CI machine), and perceiving 100 and 300 objects at 1280x960.

    python bench/perception.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.perception import perceive
from curiobot.scenes.render import render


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

    scene = scene_for_seed(30, 0)
    image = render(scene)
    print(f"render   30 objects  640x480 : {median_ms(lambda: render(scene), args.repeat)}")
    print(f"perceive 30 objects  640x480 : {median_ms(lambda: perceive(image), args.repeat)}")
    for m in (100, 300):
        big = render(scene_for_seed(m, 0, width=1280, height=960))
        ms = median_ms(lambda big=big: perceive(big), max(5, args.repeat // 3))
        print(f"perceive {m:3d} objects 1280x960 : {ms}")


if __name__ == "__main__":
    main()
