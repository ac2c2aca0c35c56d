"""Start-up benchmark: launch of `curiobot chat` to its first question, piped.

Runs the installed `curiobot chat --scene <bundled scene30>` as a fresh process
with stdin and stdout as pipes, times the moment the first line beginning
"What is the" arrives, answers at once and times the robot's reply too (the
NLU loads on a thread while a person reads the first question, so an instant
piped answer waits for it), then closes stdin (the session ends as at Ctrl-D).
Prints medians and spreads over the runs. Target: first question <= 1.5 s.

    python bench/startup.py [--runs 9] [--scene scene30]

With --importtime it also prints the ten slowest imports of one run
(python -X importtime), to see what start-up spends its time on.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path


def curiobot_command() -> list[str]:
    """The installed console script next to this interpreter, else `python -m`."""
    script = Path(sys.executable).with_name("curiobot")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "curiobot.chat"]


def time_to_first_question(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Seconds from launch to the first question, and to the reply to an instant answer.

    The second figure includes the wait for the NLU, which loads on a thread
    while a person would be reading the question: a pipe answers at once, so
    it shows the whole cold start.
    """
    started = time.perf_counter()
    proc = subprocess.Popen(
        command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    assert proc.stdout is not None and proc.stdin is not None
    try:
        for raw in proc.stdout:
            if raw.startswith(b"What is the"):
                question = time.perf_counter() - started
                break
        else:
            err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
            raise SystemExit(f"no question before the chat ended: {err.strip()}")
        proc.stdin.write(b"red circle\n")
        proc.stdin.flush()
        proc.stdout.readline()
        answered = time.perf_counter() - started
    finally:
        proc.stdin.close()
        proc.stdout.read()
        proc.wait(timeout=30)
    return question, answered


def slowest_imports(command: list[str], env: dict[str, str], n: int = 10) -> list[str]:
    """The n imports with the largest cumulative time, from -X importtime."""
    argv = [sys.executable, "-X", "importtime", "-m", "curiobot.chat", *command[-3:]]
    proc = subprocess.run(argv, input=b"", capture_output=True, env=env, timeout=60)
    rows: list[tuple[int, str]] = []
    for line in proc.stderr.decode(errors="replace").splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = line[len("import time:") :].split("|")
        if name.startswith("  " * 3):
            continue  # nested deep inside another import: its parent already counts it
        rows.append((int(cumulative), name.strip()))
    rows.sort(reverse=True)
    return [f"{c / 1000:8.1f} ms  {name}" for c, name in rows[:n]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9)
    ap.add_argument("--scene", default="scene30", help="bundled scene name")
    ap.add_argument("--importtime", action="store_true")
    args = ap.parse_args()

    from curiobot.scenes.bundled import bundled_path

    scene = bundled_path(args.scene)
    command = [*curiobot_command(), "chat", "--scene", str(scene)]
    env = dict(os.environ, CURIOBOT_STATE_DIR=os.environ.get("CURIOBOT_STATE_DIR", "/tmp"))
    time_to_first_question(command, env)  # warm the OS file cache; not counted
    runs = [time_to_first_question(command, env) for _ in range(args.runs)]
    first = [q for q, _ in runs]
    reply = [a for _, a in runs]
    print(f"curiobot chat --scene {scene.name} (piped), {len(runs)} runs:")
    print(
        f"  launch to first question: median {statistics.median(first):.3f} s "
        f"(min {min(first):.3f}, max {max(first):.3f}); target <= 1.5 s"
    )
    print(
        f"  launch to the reply to an instant first answer (NLU loaded): median "
        f"{statistics.median(reply):.3f} s (min {min(reply):.3f}, max {max(reply):.3f})"
    )
    if args.importtime:
        print("slowest imports (cumulative):")
        for line in slowest_imports(command, env):
            print("  " + line)


if __name__ == "__main__":
    main()
