"""Where the scenes run does not change the results: any concurrent.futures executor, and Dask.

Must show: a Dask LocalCluster run gives a byte-identical results.json (the
test skips, saying why, when the dask extra is not installed).
"""

from __future__ import annotations

import multiprocessing as mp
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import pytest

from curiobot.chat.batch.config import BatchConfig, random_tasks
from curiobot.chat.batch.runner import run_batch
from curiobot.chat.cli import main

CONFIG = BatchConfig(strategies=("proposed", "random"), structured=True)
TASKS = random_tasks([6, 9], 3, 11)


@pytest.fixture(scope="module")
def in_process() -> list[dict]:
    return [r.to_json() for r in run_batch(TASKS, CONFIG).runs]


def test_a_thread_pool_gives_the_same_runs(in_process: list[dict]) -> None:
    seen = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        batch = run_batch(TASKS, CONFIG, executor=pool, progress=seen.append)
    assert [r.to_json() for r in batch.runs] == in_process
    assert len(seen) == len(TASKS)


def test_a_process_pool_executor_gives_the_same_runs(in_process: list[dict]) -> None:
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context(method)) as pool:
        batch = run_batch(TASKS, CONFIG, executor=pool)
    assert [r.to_json() for r in batch.runs] == in_process


ARGS = ["batch", "--scenes", "2", "--objects", "6,8", "--strategies", "proposed,random",
        "--seed", "5", "--quiet", "--no-plots"]  # fmt: skip


def test_a_dask_local_cluster_gives_a_byte_identical_results_json(tmp_path: Path) -> None:
    pytest.importorskip("distributed", reason="the dask extra: pip install 'curiobot[dask]'")
    import json

    pool, dask = tmp_path / "pool", tmp_path / "dask"
    assert main([*ARGS, "--jobs", "2", "--out", str(pool)]) == 0
    assert main([*ARGS, "--executor", "dask", "--jobs", "2", "--out", str(dask)]) == 0
    assert (dask / "results.json").read_bytes() == (pool / "results.json").read_bytes()
    timings = json.loads((dask / "timings.json").read_text())
    assert timings["executor"] == "dask" and timings["workers"] == 2
    assert timings["scheduler"] == "LocalCluster"
    prov = json.loads((dask / "provenance.json").read_text())
    assert prov["execution"]["executor"] == "dask" and prov["execution"]["workers"] == 2


def test_dask_without_the_extra_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    assert main([*ARGS, "--executor", "dask", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'curiobot[dask]'" in err
    assert not (tmp_path / "o").exists()  # refused before anything was made


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--scheduler", "tcp://127.0.0.1:8786"], "--scheduler needs --executor dask"),
        (["--executor", "dask", "--scheduler", "tcp://127.0.0.1:8786", "--jobs", "2"],
         "--jobs does not apply with --scheduler"),
    ],
)  # fmt: skip
def test_executor_options_that_do_not_fit_are_refused(
    tmp_path: Path, extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*ARGS, "--out", str(tmp_path / "o"), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_a_dask_scheduler_address_gives_the_same_results(tmp_path: Path) -> None:
    """--scheduler ADDRESS: the batch uses a cluster it did not start (here a local one)."""
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    import logging

    pool = tmp_path / "pool"
    assert main([*ARGS, "--out", str(pool)]) == 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:  # fmt: skip
        out = tmp_path / "remote"
        argv = [*ARGS, "--executor", "dask", "--scheduler", cluster.scheduler_address]
        assert main([*argv, "--out", str(out)]) == 0
    assert (out / "results.json").read_bytes() == (pool / "results.json").read_bytes()


def test_workers_with_other_versions_are_refused() -> None:
    from curiobot.chat.batch.executors import version_mismatch

    mine = {"curiobot": "0.1.0", "spacy": "3.8.2"}
    assert version_mismatch(mine, {"tcp://a:1": dict(mine), "tcp://b:1": dict(mine)}) is None
    other = {"tcp://a:1": dict(mine), "tcp://b:1": {**mine, "spacy": "3.7.0"}}
    assert version_mismatch(mine, other) == (
        "Dask worker tcp://b:1 runs spacy 3.7.0, this machine 3.8.2: "
        "install the same versions on every worker"
    )
    assert version_mismatch(mine, {}) == "the Dask cluster has no workers"
