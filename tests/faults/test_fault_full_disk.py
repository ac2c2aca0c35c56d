"""A disk that refuses writes, for real: a file-size limit (RLIMIT_FSIZE) in a subprocess.

A tmpfs of a few kilobytes needs root to mount; a file-size limit gives the
same refusal without it (EFBIG, "File too large", as Python ignores SIGXFSZ),
at a size the test chooses: below runs.jsonl's (the batch fails mid-run), or
above it and below results.json's (it fails writing its results). Either way
the batch says in one line what it kept (results.partial.json when there is
room for it, else runs.jsonl), exits 1 without a traceback and without a
results.json, and `--resume` with room again ends with the results.json an
uninterrupted run writes.
(A chat's transcript or knowledge file on a full disk: test_fault_data_lost.py
and test_fault_saving.py.)
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

ARGV = ["batch", "--scenes", "4", "--objects", "5,6", "--strategies", "proposed,random",
        "--seed", "0", "--quiet", "--no-plots"]  # fmt: skip


def _batch(tmp_path: Path, out: Path, *extra: str, limit: int | None = None) -> tuple[int, str]:
    def limited() -> None:
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    env = dict(os.environ, CURIOBOT_STATE_DIR=str(tmp_path / "state"), TMPDIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-m", "curiobot", *ARGV, "--out", str(out), *extra],
                          capture_output=True, text=True, env=env, preexec_fn=limited,
                          timeout=600)  # fmt: skip
    return done.returncode, done.stderr


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("whole")
    code, err = _batch(tmp, tmp / "out")
    assert code == 0, err
    return tmp / "out"


@pytest.mark.parametrize("where", ["mid-run", "results"])
def test_a_batch_on_a_full_disk_says_what_it_kept_and_resumes(
    tmp_path: Path, whole: Path, where: str
) -> None:
    runs_size = (whole / "runs.jsonl").stat().st_size
    results_size = (whole / "results.json").stat().st_size
    assert results_size > runs_size + 512  # room for runs.jsonl, none for results.json
    limit = runs_size // 2 if where == "mid-run" else runs_size + 256
    out = tmp_path / "out"
    code, err = _batch(tmp_path, out, limit=limit)
    assert code == 1 and "Traceback" not in err
    (line,) = err.splitlines()
    assert line.startswith("curiobot: error: could not write ") and "File too large" in line
    assert "no results.json written; --resume continues it once there is room" in line
    assert not (out / "results.json").exists()
    partial = out / "results.partial.json"
    if partial.exists():
        doc = json.loads(partial.read_text())
        assert doc["complete"] is False and doc["interrupted_by"] == "EFBIG"
        assert f"kept in {partial}" in line
    else:
        assert f"kept in {out / 'runs.jsonl'}" in line
    if where == "mid-run":
        assert line.startswith(f"curiobot: error: could not write {out / 'runs.jsonl'}: ")
    else:
        assert "16 of 16 runs finished" in line
    # With room again, --resume ends where an uninterrupted batch does.
    code, err = _batch(tmp_path, out, "--resume")
    assert code == 0, err
    assert (out / "results.json").read_bytes() == (whole / "results.json").read_bytes()
