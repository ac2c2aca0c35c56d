"""Benchmark: how a sweep scales on Dask, and the plan for a 10,000-scene sweep.

Runs the same sample of the sweep (K scenes of 20 objects, the paper's four
strategies, NLU in the loop) with `--executor dask` on a LocalCluster of 1 and
then 2 single-threaded workers, each in a fresh process, and prints:

- seconds per run (one conversation) on one worker, and the measured speed-up
  from 1 to 2 workers;
- Amdahl's law fitted to those two points, T(w) = T1 x (f + (1 - f) / w),
  with f the share of the work that does not spread over workers (the client
  collecting results, the scheduler, shared cores);
- the 10,000-scene sweep (`--scenes 10000 --objects 20`, 40,000 runs) on 1, 2
  and 8 workers: 1 and 2 from the measured times, 8 estimated from the fit
  (one core per worker assumed), plus the measured fixed cost of starting the
  cluster and writing the files.

    python bench/scaling.py                  # K = 100, the median of 3 runs each
    python bench/scaling.py --scenes 50 --repeat 1
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SWEEP_SCENES = 10_000
STRATEGIES = 4  # the paper's


def _child_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def one_run(scenes: int, workers: int, out: Path) -> tuple[float, float, int, float]:
    """(wall seconds of the command, the batch's own seconds, runs, CPU seconds of it all)."""
    cmd = [sys.executable, "-m", "curiobot.chat", "batch", "--scenes", str(scenes)]
    cmd += ["--objects", "20", "--seed", "0", "--executor", "dask", "--jobs", str(workers)]
    cmd += ["--out", str(out), "--quiet", "--no-plots"]
    cpu = _child_cpu()
    started = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    timings = json.loads((out / "timings.json").read_text())
    # The workers are the batch's children, reaped by it: their CPU time is in here too.
    return wall, float(timings["wall_seconds"]), int(timings["runs"]), _child_cpu() - cpu


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.1f} h" if seconds >= 3600 else f"{seconds / 60:.0f} min"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", type=int, default=100, help="scenes in the sample")
    parser.add_argument("--repeat", type=int, default=3, help="runs per point (median)")
    args = parser.parse_args()
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("needs the dask extra: pip install 'curiobot[dask]'")
        return 2
    measured: dict[int, tuple[float, float]] = {}
    cpu_per_run: list[float] = []
    runs = 0
    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            samples = [one_run(args.scenes, workers, Path(tmp) / f"w{workers}_{r}")
                       for r in range(args.repeat)]  # fmt: skip
            wall = statistics.median(s[0] for s in samples)
            batch = statistics.median(s[1] for s in samples)
            runs = samples[0][2]
            measured[workers] = (wall, batch)
            cpu_per_run += [s[3] / runs for s in samples]
            print(f"{workers} worker(s): {runs} runs, batch {batch:.1f} s, command {wall:.1f} s",
                  flush=True)  # fmt: skip
    t1, t2 = measured[1][1], measured[2][1]
    per_run = t1 / runs
    speedup = t1 / t2
    # Amdahl: t2 / t1 = f + (1 - f) / 2  =>  f = 2 t2 / t1 - 1 (clamped to [0, 1]).
    f = min(1.0, max(0.0, 2 * t2 / t1 - 1))
    fixed = statistics.median(measured[w][0] - measured[w][1] for w in (1, 2))
    sweep_runs = SWEEP_SCENES * STRATEGIES
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    print(f"\nseconds per run (1 worker): {per_run:.4f}")
    print(f"CPU seconds per run (start-up included): {statistics.median(cpu_per_run):.4f}")
    print(f"speed-up 1 -> 2 workers: {speedup:.2f} x (serial share f = {f:.3f})")
    print(f"fixed cost per command (cluster start-up, files): {fixed:.1f} s")
    print(f"\n{SWEEP_SCENES:,}-scene sweep ({sweep_runs:,} runs, 20 objects, 4 strategies):")
    print(f"{'workers':>8} {'hours':>8}  basis")
    for w in (1, 2, 8):
        work = sweep_runs * per_run * (f + (1 - f) / w)
        basis = "measured" if w in (1, 2) else "estimated (Amdahl fit of 1 and 2)"
        print(f"{w:>8} {_hours(work + fixed):>8}  {basis}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
