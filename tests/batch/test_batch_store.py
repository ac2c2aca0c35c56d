"""Streaming, resuming, sharding and merging batches; provenance; folders that hold results.

Must show: an interrupted batch, resumed, gives a byte-identical results.json;
two shards merged give the same summary as one run.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from curiobot.chat.batch import runner
from curiobot.chat.batch.report import statistics_part
from curiobot.chat.batch.store import lock_folder, read_runs_file
from curiobot.chat.cli import main

#: 2 sizes x 2 seeds = 4 scenes, 2 strategies: 8 runs.
ARGS = ["batch", "--scenes", "2", "--objects", "6,8", "--strategies", "proposed,random",
        "--seed", "3", "--quiet", "--no-plots"]  # fmt: skip


def batch(out: Path, *extra: str) -> int:
    return main([*ARGS, "--out", str(out), *extra])


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The uninterrupted, unsharded batch."""
    out = tmp_path_factory.mktemp("reference") / "out"
    assert batch(out) == 0
    return out


def _interrupt_after(monkeypatch: pytest.MonkeyPatch, scenes: int) -> list[object]:
    """Ctrl-C as the scene after the first `scenes` starts (--jobs 1 runs in this process)."""
    real = runner.run_scene
    calls: list[object] = []

    def run_scene(task, *args, **kwargs):
        calls.append(task)
        if len(calls) > scenes:
            raise KeyboardInterrupt
        return real(task, *args, **kwargs)

    monkeypatch.setattr(runner, "run_scene", run_scene)
    return calls


def _count_scenes(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    real = runner.run_scene
    calls: list[object] = []

    def run_scene(task, *args, **kwargs):
        calls.append(task)
        return real(task, *args, **kwargs)

    monkeypatch.setattr(runner, "run_scene", run_scene)
    return calls


def test_interrupted_batch_resumed_gives_a_byte_identical_results_json(
    tmp_path: Path, reference: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    out = tmp_path / "out"
    _interrupt_after(monkeypatch, 2)
    assert batch(out) == 130
    err = capsys.readouterr().err
    assert "4 of 8 runs finished" in err and "--resume" in err
    assert not (out / "results.json").exists()
    stream = read_runs_file(out / "runs.jsonl", ["proposed", "random"])
    assert len(stream.runs) == 4 and len(stream.sessions) == 1
    assert stream.sessions[0].execution["interrupted_by"] == "SIGINT"

    monkeypatch.undo()
    ran = _count_scenes(monkeypatch)
    assert batch(out, "--resume") == 0
    assert len(ran) == 2  # only the two scenes not finished before
    assert (out / "results.json").read_bytes() == (reference / "results.json").read_bytes()
    assert (out / "results.csv").read_bytes() == (reference / "results.csv").read_bytes()
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["runs"] == 4 and len(prov["earlier_sessions"]) == 1
    assert "--resume" in prov["command"]
    timings = json.loads((out / "timings.json").read_text())
    assert timings["runs"] == 4 and timings["runs_resumed"] == 4
    # Resuming a finished batch does no work and changes nothing.
    ran.clear()
    assert batch(out, "--resume") == 0
    assert ran == []
    assert (out / "results.json").read_bytes() == (reference / "results.json").read_bytes()


def test_a_torn_last_line_is_dropped_on_resume(
    tmp_path: Path, reference: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "out"
    _interrupt_after(monkeypatch, 3)
    assert batch(out) == 130
    monkeypatch.undo()
    path = out / "runs.jsonl"
    data = path.read_bytes().rstrip(b"\n")
    lines = data.split(b"\n")
    last_run = max(i for i, line in enumerate(lines) if b'"strategy"' in line)
    # A kill in the middle of the last scene's write: its second run half written.
    torn = b"\n".join(lines[: last_run + 1])
    path.write_bytes(torn[: len(torn) - 40])
    stream = read_runs_file(path, ["proposed", "random"])
    assert len(stream.runs) == 4 and stream.dropped == 2  # the torn line, and its scene's other run
    ran = _count_scenes(monkeypatch)
    assert batch(out, "--resume") == 0
    assert len(ran) == 2
    assert (out / "results.json").read_bytes() == (reference / "results.json").read_bytes()


def test_a_killed_batch_resumes(tmp_path: Path, reference: Path) -> None:
    """SIGKILL cannot be handled: what runs.jsonl holds is all that is left, and enough."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "curiobot.chat", *ARGS, "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    path = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if path.exists() and path.read_bytes().count(b'"strategy"') >= 2:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "results.json").exists()
    assert batch(out, "--resume") == 0
    assert (out / "results.json").read_bytes() == (reference / "results.json").read_bytes()
    assert not list(out.glob(".curiobot-batch-*"))  # the killed batch's staging folder is gone


def test_resume_refuses_other_settings(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    _interrupt_after(monkeypatch, 1)
    assert batch(out) == 130
    monkeypatch.undo()
    capsys.readouterr()
    argv = [*ARGS, "--out", str(out), "--resume"]
    argv[argv.index("--seed") + 1] = "4"
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "other settings (seed: 3 there, 4 now)" in err
    assert (out / "runs.jsonl").exists()  # kept for a resume with the right options


def test_a_folder_with_results_needs_force_or_resume(
    tmp_path: Path, reference: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    for name in ("results.json", "runs.jsonl"):
        (out / name).write_bytes((reference / name).read_bytes())
    before = (out / "results.json").read_bytes()
    assert batch(out) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already holds results" in err and "--force" in err
    assert (out / "results.json").read_bytes() == before
    with pytest.raises(SystemExit) as exc:  # one or the other
        main([*ARGS, "--out", str(out), "--force", "--resume"])
    assert exc.value.code == 2


def test_force_with_no_plots_removes_the_old_plots(tmp_path: Path, reference: Path) -> None:
    out = tmp_path / "out"
    argv = [a for a in ARGS if a != "--no-plots"]
    argv[argv.index("--objects") + 1] = "6"
    assert main([*argv, "--out", str(out), "--format", "png,svg"]) == 0
    assert (out / "knowledge.png").exists() and (out / "sizes.svg").exists()
    assert main([*argv, "--out", str(out), "--force", "--no-plots"]) == 0
    assert not [p.name for p in out.iterdir() if p.suffix in (".png", ".svg", ".pdf")]
    assert (out / "results.json").exists()


def test_one_batch_at_a_time_in_a_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    held = lock_folder(out)
    try:
        assert batch(out) == 2
    finally:
        held.release()
    assert "another curiobot batch is writing in" in capsys.readouterr().err
    assert not (out / "runs.jsonl").exists()


def test_two_shards_merged_give_the_same_summary_as_one_run(
    tmp_path: Path, reference: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shards = [tmp_path / f"shard{i}" for i in (1, 2)]
    for i, folder in enumerate(shards, start=1):
        assert batch(folder, "--shard", f"{i}/2") == 0
        doc = json.loads((folder / "results.json").read_text())
        assert doc["settings"]["shard"] == {"index": i, "count": 2}
        assert len(doc["runs"]) == 4  # every other scene
    merged = tmp_path / "merged"
    capsys.readouterr()
    assert main(["report", *map(str, shards), "--out", str(merged), "--no-plots"]) == 0
    printed = capsys.readouterr().out
    assert "Paired Wilcoxon" in printed and "Bootstrap 95%" in printed
    assert (merged / "results.json").read_bytes() == (reference / "results.json").read_bytes()
    ours, theirs = ((f / "summary.md").read_text() for f in (merged, reference))
    assert statistics_part(ours) == statistics_part(theirs) and "Bootstrap 95%" in ours
    assert ours.startswith("Provenance") and ours != statistics_part(ours)
    prov = json.loads((merged / "provenance.json").read_text())
    assert [s["folder"] for s in prov["sources"]] == [str(p.resolve()) for p in shards]
    assert all(s["provenance"]["command"].endswith(f"{i}/2")
               for i, s in enumerate(prov["sources"], start=1))  # fmt: skip


def test_report_refuses_folders_of_other_settings_and_marks_missing_shards(
    tmp_path: Path, reference: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    one = tmp_path / "one"
    assert batch(one, "--shard", "1/2") == 0
    other = tmp_path / "other"
    argv = [*ARGS, "--out", str(other), "--shard", "2/2"]
    argv[argv.index("--strategies") + 1] = "proposed"
    assert main(argv) == 0
    capsys.readouterr()
    merged = tmp_path / "merged"
    assert main(["report", str(one), str(other), "--out", str(merged), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "other settings" in err and "strategies" in err
    assert not (merged / "results.json").exists()
    # One shard alone: the merge says what is missing, and results.json says which shard,
    # as its batch did (so that it still merges with the other shards).
    assert main(["report", str(one), "--out", str(merged), "--quiet", "--no-plots"]) == 0
    assert "hold 2 of the 4 scenes" in capsys.readouterr().err
    doc = json.loads((merged / "results.json").read_text())
    assert doc["settings"]["shard"] == {"index": 1, "count": 2} and "shards" not in doc["settings"]
    # An unfinished folder is named as such.
    assert main(["report", str(tmp_path / "nothing"), "--out", str(tmp_path / "x")]) == 2
    assert "is not a directory" in capsys.readouterr().err


@pytest.mark.parametrize("shard", ["0/2", "3/2", "1", "a/b", "1/0"])
def test_bad_shards_are_one_line_and_exit_2(
    tmp_path: Path, shard: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        batch(tmp_path / "out", "--shard", shard)
    assert exc.value.code == 2
    assert "expected a shard like 1/4" in capsys.readouterr().err


def test_a_shard_without_scenes_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert batch(tmp_path / "out", "--shard", "5/5") == 2
    assert "shard 5/5 has no scenes" in capsys.readouterr().err


def test_provenance_is_recorded_and_results_json_holds_none_of_it(reference: Path) -> None:
    prov = json.loads((reference / "provenance.json").read_text())
    for key in ("curiobot", "python", "numpy", "opencv", "spacy", "scipy"):
        assert prov["versions"][key], key
    assert prov["command"].startswith("curiobot batch --scenes 2 --objects 6,8 ")
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", prov["started"])
    assert prov["started"] <= prov["ended"] and prov["cpus"] >= 1
    assert prov["execution"] == {"executor": "process", "jobs": 1, "scheduler": None}
    from curiobot.chat.batch.provenance import source_root

    if (source_root() / ".git").exists():
        assert re.fullmatch(r"[0-9a-f]{40}", prov["git"]["commit"])
    summary = (reference / "summary.md").read_text()
    assert summary.startswith("Provenance")
    assert f"curiobot {prov['versions']['curiobot']}" in summary
    results = (reference / "results.json").read_text()
    assert prov["started"][:10] not in results and str(reference) not in results
    assert "cpus" not in results and "python" not in results.lower()
