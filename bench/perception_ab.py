"""A/B benchmark: perception of this tree against another copy of the code, alternating.

On a shared, noisy machine two runs minutes apart are not comparable; this
alternates the two versions in separate processes, round after round, so
both see the same load, and prints the median wall and CPU milliseconds per
picture of each, and their ratio.

    # a frozen copy of another commit's code, importable as curiobot:
    mkdir -p /tmp/base/curiobot && git archive COMMIT src/curiobot scenes | tar -x -C /tmp/base
    cp -r /tmp/base/src/curiobot/. /tmp/base/curiobot && mv /tmp/base/scenes /tmp/base/curiobot/
    python bench/perception_ab.py /tmp/base [--rounds 6] [--repeat 10]

Version A is the one first on PYTHONPATH (the given folder), B this tree's installed code.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: The pictures timed: (label, objects, width, height) of an own render (seed 0),
#: or (label, foreign condition, 0, 0) of a foreign picture (tests/foreign, seed 0).
PICTURES: tuple[tuple[str, int | str, int, int], ...] = (
    ("30 objects  640x480", 30, 640, 480),
    ("60 objects 1920x1080", 60, 1920, 1080),
    ("foreign clean", "clean", 0, 0),
    ("foreign gradient", "gradient", 0, 0),
    ("foreign jpeg", "jpeg", 0, 0),
)


def worker(repeat: int) -> None:
    """Time perception of each picture `repeat` times; print the times as JSON."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "foreign"))
    import foreign_drawer

    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.perception import perceive
    from curiobot.scenes.render import render

    out: dict[str, object] = {"module": sys.modules["curiobot.scenes.perception"].__file__}
    for label, what, w, h in PICTURES:
        if isinstance(what, str):
            image = foreign_drawer.draw(what, 0).image
        else:
            image = render(scene_for_seed(what, 0, width=w, height=h))
        perceive(image)  # warm caches and lazy imports
        wall, cpu = [], []
        for _ in range(repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            perceive(image)
            wall.append((time.perf_counter() - w0) * 1000.0)
            cpu.append((time.process_time() - c0) * 1000.0)
        out[label] = {"wall": wall, "cpu": cpu}
    print(json.dumps(out))


def run(path: str | None, repeat: int) -> dict[str, object]:
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = path + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, __file__, "--worker", "--repeat", str(repeat)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base", nargs="?", help="folder holding version A's curiobot package")
    parser.add_argument("--rounds", type=int, default=6, help="processes per version")
    parser.add_argument("--repeat", type=int, default=10, help="timed runs per picture and process")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.repeat)
        return
    if args.base is None or not (Path(args.base) / "curiobot").is_dir():
        parser.error("give the folder that holds version A's curiobot package")
    times: dict[str, dict[str, dict[str, list[float]]]] = {"A": {}, "B": {}}
    modules = {}
    for r in range(args.rounds):
        for version in ("A", "B") if r % 2 == 0 else ("B", "A"):
            got = run(args.base if version == "A" else None, args.repeat)
            modules[version] = got.pop("module")
            for label, t in got.items():
                slot = times[version].setdefault(label, {"wall": [], "cpu": []})
                slot["wall"] += t["wall"]  # type: ignore[index]
                slot["cpu"] += t["cpu"]  # type: ignore[index]
    print(f"A: {modules['A']}\nB: {modules['B']}")
    print(f"{args.rounds} processes per version, {args.repeat} runs each; medians in ms")
    heads = ("A wall", "B wall", "B/A", "A cpu", "B cpu", "B/A")
    print(f"{'picture':22s} " + " ".join(f"{h:>8s}" if "/" not in h else f"{h:>6s}" for h in heads))
    for label, *_ in PICTURES:
        a, b = times["A"][label], times["B"][label]
        aw, bw = statistics.median(a["wall"]), statistics.median(b["wall"])
        ac, bc = statistics.median(a["cpu"]), statistics.median(b["cpu"])
        print(f"{label:22s} {aw:8.2f} {bw:8.2f} {bw / aw:6.2f} {ac:8.2f} {bc:8.2f} {bc / ac:6.2f}")


if __name__ == "__main__":
    main()
