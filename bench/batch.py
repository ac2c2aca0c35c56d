"""Benchmark: the paper's full batch experiment, and how its time grows with the scenes.

The full experiment is 3 sizes (12, 20, 30 objects) x 100 random scenes x the
paper's 4 strategies = 1,200 conversations, every scene perceived from its
pixels and every reply parsed by the NLU, run as a user runs it:
`curiobot batch --scenes K --objects 12,20,30 --jobs 2` in a fresh process
(start-up, result files and plots included). Target: 60 s or less for
K = 100 on a 2-core machine.

    python bench/batch.py                 # K = 25, 50, 100; one run each
    python bench/batch.py --repeat 3      # the median of three runs per K
    python bench/batch.py --scenes 100 --jobs 1
    python bench/batch.py --scenes 100 --executors process,dask --repeat 3

Prints, per K and executor: the median wall time of the command, the batch's
own time (timings.json: runs only), milliseconds per conversation, and the time
relative to the first row (linear growth doubles with the scenes). The
`dask` rows run the same command with `--executor dask`: a LocalCluster of
--jobs single-threaded workers (start-up included in the wall time). Target:
within 15% of the process pool's wall time. Without the dask extra, its rows
are left out.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def one_run(
    scenes: int, jobs: int, structured: bool, out: Path, executor: str = "process"
) -> tuple[float, float]:
    """(wall seconds of the whole command, the batch's own wall seconds)."""
    cmd = [sys.executable, "-m", "curiobot.chat", "batch", "--scenes", str(scenes)]
    cmd += ["--objects", "12,20,30", "--seed", "0", "--jobs", str(jobs), "--out", str(out)]
    cmd += ["--quiet", "--executor", executor] + (["--structured"] if structured else [])
    started = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    timings = json.loads((out / "timings.json").read_text())
    return wall, float(timings["wall_seconds"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", default="25,50,100", help="scenes per size, comma-separated")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="runs per point (median)")
    parser.add_argument("--structured", action="store_true", help="bypass the NLU")
    parser.add_argument(
        "--executors", default=None, help="process, dask or both (default: dask if installed)"
    )
    args = parser.parse_args()
    sizes = [int(k) for k in args.scenes.split(",")]
    executors = _executors(args.executors)
    mode = "structured" if args.structured else "NLU in the loop"
    print(f"curiobot batch: 3 sizes x K scenes x 4 strategies, --jobs {args.jobs}, {mode}")
    print(f"load average: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs", flush=True)
    print(f"{'K':>5} {'executor':>8} {'runs':>6} {'wall s':>8} {'batch s':>8} {'ms/run':>7} "
          f"{'x first':>8} {'x pool':>7}")  # fmt: skip
    first: float | None = None
    with tempfile.TemporaryDirectory() as tmp:
        for k in sizes:
            pool: float | None = None
            # Executors take turns within each repeat, so that a change in the machine's
            # load during the benchmark falls on both alike.
            by_executor: dict[str, list[tuple[float, float]]] = {e: [] for e in executors}
            for r in range(args.repeat):
                for executor in executors:
                    out = Path(tmp) / f"k{k}_{executor}_{r}"
                    by_executor[executor].append(one_run(k, args.jobs, args.structured, out,
                                                         executor))  # fmt: skip
            for executor in executors:
                samples = by_executor[executor]
                wall = statistics.median(s[0] for s in samples)
                batch = statistics.median(s[1] for s in samples)
                runs = 3 * k * 4
                first = first or wall
                pool = pool or (wall if executor == "process" else None)
                vs = f"{wall / pool:>7.2f}" if pool else f"{'-':>7}"
                print(
                    f"{k:>5} {executor:>8} {runs:>6} {wall:>8.1f} {batch:>8.1f} "
                    f"{1000 * batch / runs:>7.1f} {wall / first:>8.2f} {vs}",
                    flush=True,
                )
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    if 100 in sizes:
        print("full paper experiment (K = 100): see the K = 100 row; target <= 60 s")
    return 0


def _executors(text: str | None) -> list[str]:
    if text is not None:
        return [e.strip() for e in text.split(",") if e.strip()]
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("(no dask rows: pip install 'curiobot[dask]')")
        return ["process"]
    return ["process", "dask"]


if __name__ == "__main__":
    sys.exit(main())
