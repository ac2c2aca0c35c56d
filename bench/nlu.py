"""NLU benchmark: median time to parse one reply, and the cold load of the pipeline.

Parse time: every reply of tests/nlu/*.tsv (with its expect, and its question
where the table gives one) is parsed once to warm up, then `--rounds` more
times, each a first reading (the parser's kept analyses of texts, and of
the question, are cleared before it); the figure is the median over all
single-reply timings. Target: median <= 0.5 ms.

Cold load: a fresh Python process times `import curiobot.nlu` plus
`load_parser()` (spaCy import, blank English, lookup lemmatizer, word lists,
matchers), `--loads` times; the figure is the median wall time. Its CPU
time and the whole subprocess wall time (interpreter start-up included) are
printed beside it: on a busy machine the CPU time is the steadier figure.
Target: median <= 1.0 s.

    python bench/nlu.py [--rounds 20] [--loads 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

TABLES = Path(__file__).resolve().parent.parent / "tests" / "nlu"
_COLD = (
    "import time; t, c = time.perf_counter(), time.process_time(); "
    "from curiobot.nlu import load_parser; p = load_parser(); "
    "print(time.perf_counter() - t, time.process_time() - c)"
)


def replies() -> list[tuple[str, str | None, str | None]]:
    """(reply, expect, question) of every table row, as tests/nlu/nlu_table.py reads them."""
    out: list[tuple[str, str | None, str | None]] = []
    for path in sorted(TABLES.glob("*.tsv")):
        columns: list[str] = []
        for line in path.read_text(encoding="utf-8").splitlines():
            if not line.strip() or line.startswith("#"):
                continue
            cells = line.split("\t")
            if not columns:
                columns = cells  # the header names the columns
                continue
            row = dict(zip(columns, cells, strict=False))
            reply = row["reply"]
            if reply.startswith('"'):
                reply = json.loads(reply)
            question = row.get("question", "-")
            out.append(
                (
                    reply,
                    None if row["expect"] == "-" else row["expect"],
                    None if question == "-" else question,
                )
            )
    return out


def parse_times(rounds: int) -> list[float]:
    from curiobot.nlu import load_parser

    parser = load_parser()
    cases = replies()
    for text, expect, question in cases:  # warm-up: lazily built spaCy state, caches
        parser.parse(text, expect, question=question)
    times: list[float] = []
    clock = time.perf_counter
    for _ in range(rounds):
        for text, expect, question in cases:
            # A first reading: the parser keeps analyses of texts it has seen,
            # which would make every round after the first a lookup.
            parser.clear_cache()
            start = clock()
            parser.parse(text, expect, question=question)
            times.append(clock() - start)
    return times


def cold_loads(loads: int) -> list[tuple[float, float, float]]:
    """(load wall s, load CPU s, whole-subprocess wall s) for fresh processes."""
    out: list[tuple[float, float, float]] = []
    for _ in range(loads):
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", _COLD], capture_output=True, text=True, check=True
        )
        wall = time.perf_counter() - start
        load, cpu = map(float, proc.stdout.split())
        out.append((load, cpu, wall))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=20, help="timed passes over the replies")
    ap.add_argument("--loads", type=int, default=5, help="fresh processes for the cold load")
    args = ap.parse_args()

    n = len(replies())
    times = parse_times(args.rounds)
    med = statistics.median(times) * 1e3
    p90 = statistics.quantiles(times, n=10)[-1] * 1e3
    print(f"parse: {n} replies x {args.rounds} rounds")
    print(f"  median {med:.3f} ms per reply (p90 {p90:.3f} ms, max {max(times) * 1e3:.3f} ms)")
    print(f"  target <= 0.5 ms: {'ok' if med <= 0.5 else 'MISSED'}")

    loads = cold_loads(args.loads)
    load_med = statistics.median(x for x, _, _ in loads)
    cpu_med = statistics.median(c for _, c, _ in loads)
    wall_med = statistics.median(w for _, _, w in loads)
    print(f"cold load: {args.loads} fresh processes, import curiobot.nlu + load_parser()")
    print(f"  median {load_med:.3f} s wall, {cpu_med:.3f} s CPU (whole process {wall_med:.3f} s)")
    print(f"  target <= 1.0 s: {'ok' if load_med <= 1.0 else 'MISSED'}")
    if cpu_med < 0.8 * load_med:
        print("  (CPU time well under wall time: the machine is busy; rerun when it is idle)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
