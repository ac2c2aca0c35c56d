"""The batch-interrupt test: SIGINT and SIGTERM at random moments, --jobs 1 and 2.

A small real batch (forked from a warm process, in a process group of its
own) is first run to the end, to learn how long it takes; then it is run
again and again and signalled at a random moment of that span: while it
starts, mid-conversation, while it writes its files. (The random rounds
leave the plots out, which take seconds; one more test signals a batch in
the middle of its plotting.) Afterwards:

- the exit status is 130 (SIGINT) or 143 (SIGTERM), or 0 when the signal came
  after the batch had finished, and then its results are whole;
- no result file that looks complete is left (results.json, results.csv,
  timings.json, summary.md, the plots), no staging folder either; what was
  kept is results.partial.json, marked incomplete, and one line says so;
- no process of the batch's group is left running (no orphaned worker).

SIGINT goes to the whole group half the time (as Ctrl-C in a terminal does)
and to the parent alone otherwise (as `kill -INT` does).
"""

from __future__ import annotations

import json
import os
import random
import signal
import time
from pathlib import Path

import pytest
from _reliability_support import live_group_members, shared_zygote, spawn_env, wait_for

from curiobot.chat.batch.plots import PLOT_FILES

ROUNDS = 6  # per (jobs, signal)
COMPLETE_LOOKING = ("results.json", "results.csv", "timings.json", "summary.md", *PLOT_FILES)


def _argv(out: Path, jobs: int, plots: bool = False) -> list[str]:
    return ["batch", "--scenes", "2", "--objects", "6,8", "--strategies", "proposed,random",
            "--seed", "0", "--jobs", str(jobs), "--out", str(out), "--quiet",
            *([] if plots else ["--no-plots"])]  # fmt: skip


def _run(
    tmp_path: Path, name: str, jobs: int, sig: int | None, at: float, group: bool
) -> tuple[Path, int, str, float]:
    zygote = shared_zygote()
    out = tmp_path / name
    err = tmp_path / f"{name}.err"
    started = time.monotonic()
    pid = zygote.spawn(_argv(out, jobs), tmp_path, spawn_env(tmp_path),
                       stdout=tmp_path / f"{name}.out", stderr=err, group=True)  # fmt: skip
    if sig is not None:
        time.sleep(max(0.0, at - (time.monotonic() - started)))
        try:
            if group:
                os.killpg(pid, sig)
            else:
                os.kill(pid, sig)
        except ProcessLookupError:
            pass
    status = zygote.wait(pid, timeout=120)
    elapsed = time.monotonic() - started
    # The workers are gone (the kernel may take a moment to reap them).
    assert wait_for(lambda: not live_group_members(pid), 5), live_group_members(pid)
    return out, status, err.read_text(), elapsed


def _check_complete(out: Path) -> None:
    doc = json.loads((out / "results.json").read_text())
    assert len(doc["runs"]) == 2 * 2 * 2  # scenes x sizes x strategies
    assert not (out / "results.partial.json").exists()


def _check_interrupted(out: Path, err: str, sig: int) -> None:
    left = sorted(p.name for p in out.iterdir()) if out.exists() else []
    assert not set(left) & set(COMPLETE_LOOKING), left
    assert not [n for n in left if n.startswith(".curiobot-")], left  # no staging folder
    lines = err.splitlines()
    name = "SIGINT" if sig == signal.SIGINT else "SIGTERM"
    if lines:  # nothing at all only when the signal beat the program's own start
        assert len(lines) == 1 and lines[0].startswith(f"curiobot: interrupted by {name}: "), err
    partial = out / "results.partial.json"
    if partial.exists():
        doc = json.loads(partial.read_text())
        assert doc["complete"] is False and doc["interrupted_by"] == name
        # All 8 may be finished when the signal came while the outputs were written.
        assert doc["runs_finished"] == len(doc["runs"]) <= doc["runs_planned"] == 8
        assert f"kept in {partial}" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("jobs", [1, 2])
def test_batch_interrupted_at_random_moments(tmp_path: Path, jobs: int) -> None:
    spans = []
    for name in ("full1", "full2"):  # the faster of two: a busy machine slows one down
        out, status, err, elapsed = _run(tmp_path, name, jobs, None, 0.0, False)
        assert status == 0, err
        _check_complete(out)
        spans.append(elapsed)
    span = min(spans)
    rng = random.Random(jobs)
    interrupted = 0
    for n in range(2 * ROUNDS):
        sig = signal.SIGINT if n % 2 == 0 else signal.SIGTERM
        group = sig == signal.SIGINT and n % 4 == 0
        at = rng.uniform(0.0, span * 0.9)
        out, status, err, _ = _run(tmp_path, f"r{n}", jobs, sig, at, group)
        if status == 0:  # the signal came after it had finished
            _check_complete(out)
            continue
        assert status == 128 + sig, (status, at, err)
        _check_interrupted(out, err, sig)
        interrupted += 1
    assert interrupted >= ROUNDS  # most rounds really were cut short


@pytest.mark.parametrize("jobs", [1, 2])
def test_batch_interrupted_while_it_plots(tmp_path: Path, jobs: int) -> None:
    """--force clears an earlier batch's results at the start; a SIGTERM mid-plot leaves none."""
    out = tmp_path / "again"
    out.mkdir()
    (out / "results.json").write_text('{"runs": []}')  # an earlier batch's
    (out / "knowledge.png").write_bytes(b"old")
    zygote = shared_zygote()
    pid = zygote.spawn([*_argv(out, jobs, plots=True), "--force"], tmp_path, spawn_env(tmp_path),
                       stdout=tmp_path / "o", stderr=tmp_path / "e", group=True)  # fmt: skip
    # The staged results.csv is written just before the plots.
    assert wait_for(lambda: bool(list(out.glob(".curiobot-batch-*/results.csv"))), 60)
    os.kill(pid, signal.SIGTERM)
    assert zygote.wait(pid) == 143
    err = (tmp_path / "e").read_text()
    _check_interrupted(out, err, signal.SIGTERM)
    assert "8 of 8 runs finished" in err
    assert wait_for(lambda: not live_group_members(pid), 5)


def test_ctrl_c_mid_conversation_stops_the_batch_it_is_not_a_quit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """--jobs 1 runs in-process: Ctrl-C in a conversation used to count as the human leaving."""
    from curiobot.chat.cli import main
    from curiobot.chat.sim.human import SimulatedHuman

    real_act = SimulatedHuman.act
    calls = {"n": 0}

    def act(self: SimulatedHuman) -> object:
        calls["n"] += 1
        if calls["n"] == 12:
            raise KeyboardInterrupt  # Ctrl-C while the simulated human "types"
        return real_act(self)

    monkeypatch.setattr(SimulatedHuman, "act", act)
    out = tmp_path / "out"
    assert main(_argv(out, 1)) == 130
    err = capsys.readouterr().err
    _check_interrupted(out, err, signal.SIGINT)
    doc = json.loads((out / "results.partial.json").read_text())
    assert 0 < doc["runs_finished"] < 8 and calls["n"] == 12  # it stopped there
    assert all(r["stop_reason"] != "quit" for r in doc["runs"])  # no run recorded as "quit"


@pytest.mark.parametrize("bad", ["out", "log-dir"])
def test_unusable_output_folders_are_refused_before_any_work(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    bad: str,
) -> None:
    from _reliability_support import read_only

    from curiobot.chat.batch import runner
    from curiobot.chat.cli import main

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("the batch started working")

    monkeypatch.setattr(runner, "run_batch", no_work)
    locked = tmp_path / "locked"
    locked.mkdir()
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    argv = _argv(tmp_path / "fine", 1)
    with read_only(locked):
        if bad == "out":
            argv[argv.index("--out") + 1] = str(locked)
            code = main(argv)
            expected = f"cannot write in output directory {locked}"
        else:
            code = main([*argv, "--log-dir", str(a_file / "logs")])
            expected = "--log-dir"
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expected in err, err
    assert not any(locked.iterdir()) and a_file.read_text() == "x"


def test_workers_die_with_a_parent_killed_outright(tmp_path: Path) -> None:
    """SIGKILL cannot be handled: the kernel ends the workers (parent-death signal)."""
    zygote = shared_zygote()
    out = tmp_path / "killed"
    argv = ["batch", "--scenes", "6", "--objects", "12", "--strategies", "all", "--jobs", "2",
            "--out", str(out), "--quiet", "--no-plots"]  # fmt: skip
    pid = zygote.spawn(argv, tmp_path, spawn_env(tmp_path), stdout=tmp_path / "o",
                       stderr=tmp_path / "e", group=True)  # fmt: skip
    assert wait_for(lambda: len(live_group_members(pid)) >= 3, 30)  # parent and two workers
    os.kill(pid, signal.SIGKILL)
    assert zygote.wait(pid) == -signal.SIGKILL
    assert wait_for(lambda: not live_group_members(pid), 3), live_group_members(pid)
    assert "Traceback" not in (tmp_path / "e").read_text()
    assert not (out / "results.json").exists()
