"""Where a batch's scenes run: the local process pool, any `concurrent.futures` executor, or Dask.

One scene is one task (`chat.batch.runner.run_scene`): every random choice in
it is seeded from the scene, never from the process or the order of work, and
the runs are sorted afterwards, so results.json is byte-identical whichever
executor ran them and in whatever order they came back.

- The default, `--executor process`, is the runner's own multiprocessing pool
  (forked workers that share the loaded parser; see `chat.batch.runner`).
- `run_batch(..., executor=E)` takes any `concurrent.futures.Executor`
  (a `ProcessPoolExecutor`, `loky`, `mpi4py.futures`, a Dask client's
  `get_executor()`): the scenes are submitted to it and collected as they finish.
- `--executor dask` (the optional extra, `pip install 'curiobot[dask]'`) runs
  them on a Dask distributed cluster: the scheduler at `--scheduler ADDRESS`,
  or a `LocalCluster` of `--jobs` single-threaded worker processes started for
  the batch. The workers must run the same curiobot and library versions as
  the client (checked before any work, since other versions may give other
  runs).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, TypeVar

from curiobot.chat.errors import UsageError

T = TypeVar("T")
R = TypeVar("R")

EXECUTORS: tuple[str, ...] = ("process", "dask")
DASK_HINT = "pip install 'curiobot[dask]'"
#: Seconds to wait for a remote scheduler to answer.
CONNECT_TIMEOUT = 30


def iter_on_executor(executor: cf.Executor, fn: Callable[[T], R], work: Iterable[T]) -> Iterator[R]:
    """fn over the work on any concurrent.futures executor, results as they finish.

    Every item is submitted at once (the executor queues them); when the
    caller stops early (an interrupt), the items not yet started are cancelled.
    """
    futures = [executor.submit(fn, item) for item in work]
    try:
        for future in cf.as_completed(futures):
            yield future.result()
    finally:
        for future in futures:
            future.cancel()


@dataclass
class Execution:
    """An executor for the batch, and how to describe it in timings and provenance."""

    executor: cf.Executor | None
    info: dict[str, Any] = field(default_factory=dict)


def _worker_versions() -> dict[str, str | None]:
    """Run on each Dask worker: the versions that decide a run's results."""
    from curiobot.chat.batch.provenance import versions

    return {k: v for k, v in versions().items() if k != "matplotlib"}


def require_dask() -> None:
    """Fail early, in one line, when the dask extra is not installed."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UsageError(f"--executor dask needs Dask's distributed: {DASK_HINT}") from None


@contextlib.contextmanager
def dask_execution(scheduler: str | None, workers: int) -> Iterator[Execution]:
    """A Dask client's executor: on the scheduler at `scheduler`, or a LocalCluster.

    The LocalCluster has `workers` worker processes of one thread each (the
    work is CPU-bound Python: threads would share one interpreter lock), no
    dashboard, and its logs silenced (a worker's heartbeat that races the
    shutdown would print a traceback; a task's own error still reaches the
    batch as an exception); it is closed when the batch ends or is interrupted.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError(f"--executor dask needs Dask's distributed: {DASK_HINT}") from None
    cluster = None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True,
                dashboard_address=None, silence_logs=logging.CRITICAL,
            )  # fmt: skip
            stack.enter_context(cluster)
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(scheduler, timeout=CONNECT_TIMEOUT))
            except (OSError, TimeoutError, ValueError) as exc:
                raise UsageError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        _check_workers(client)
        info = {
            "executor": "dask",
            "scheduler": "LocalCluster" if scheduler is None else scheduler,
            "workers": len(client.scheduler_info().get("workers", {})),
        }
        yield Execution(client.get_executor(pure=False), info)


def _check_workers(client: Any) -> None:
    """Every worker must have the client's versions of curiobot and its libraries."""
    problem = version_mismatch(_worker_versions(), client.run(_worker_versions))
    if problem is not None:
        raise UsageError(problem)


def version_mismatch(
    mine: dict[str, str | None], theirs: dict[str, dict[str, str | None]]
) -> str | None:
    """The one-line reason the workers cannot run this batch, or None when they can."""
    if not theirs:
        return "the Dask cluster has no workers"
    for address, found in sorted(theirs.items()):
        differ = [k for k in mine if found.get(k) != mine[k]]
        if differ:
            k = differ[0]
            return (
                f"Dask worker {address} runs {k} {found.get(k)}, this machine {mine[k]}: "
                "install the same versions on every worker"
            )
    return None


@contextlib.contextmanager
def execution(name: str, *, jobs: int, scheduler: str | None = None) -> Iterator[Execution]:
    """The executor a command asked for, by name (see the module docstring)."""
    if name == "process":
        yield Execution(None, {"executor": "process", "jobs": jobs})
    elif name == "dask":
        with dask_execution(scheduler, jobs) as ex:
            yield ex
    else:
        raise UsageError(f"unknown executor {name!r}; choose from {', '.join(EXECUTORS)}")
