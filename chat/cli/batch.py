"""`curiobot batch`: strategies side by side over many scenes, the oracle answering.

Scenes: `--scenes K --objects 12,20,30` runs the random scenes with seeds
S..S+K-1 of every size (the scene `curiobot scene new --objects N --seed S`
writes). `--bundled` runs the three bundled scenes (scene12, scene20,
scene30; the paper's Fig. 3 and Fig. 6) instead, once each, with seed S for the
initial subset, the oracle and the tie-breaks; `--objects` then picks which of
them. Initial knowledge: `--initial K` objects of each scene drawn from the
scene seed (4 by default), or `--knows "pink star, ..."` (the default for
`--bundled`, as in the paper's Sec. 4.2, is the paper's four objects).

Output: every file is made in a staging folder inside DIR and moved into DIR
when the batch has finished, results.json last, so that DIR never holds a
result file that looks complete and is not. Outputs of an earlier batch in DIR
are removed when the work starts. Ctrl-C or SIGTERM stops the batch (and its
worker processes): the runs finished so far are kept in
DIR/results.partial.json, marked incomplete, one line says so, and the exit
status is 130 or 143. --out and --log-dir are checked before any work starts.

Streaming, resuming, sharding (chat.batch.store): every finished scene's runs
are appended to DIR/runs.jsonl; --resume continues an interrupted batch from
it, and --shard i/n runs every n-th scene (`curiobot report` merges shards).
A DIR that holds results is refused unless --force or --resume is given.
DIR/provenance.json records versions, command, times and CPUs
(chat.batch.provenance); --executor dask runs the scenes on a Dask cluster
(chat.batch.executors).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.cli.args import add_figure_options, options_of
from curiobot.chat.cli.args import count as _count
from curiobot.chat.cli.args import features as _features
from curiobot.chat.errors import UsageError

if TYPE_CHECKING:
    from curiobot.chat.batch.config import BatchConfig, SceneTask
    from curiobot.chat.batch.results import RunResult
    from curiobot.chat.batch.store import BatchFolder

DEFAULT_OUT = "batch-out"
#: What a batch writes into --out; an earlier batch's copies go when a new one starts.
OUTPUT_FILES = ("results.json", "results.csv", "timings.json", "summary.md", "provenance.json")
PARTIAL_FILE = "results.partial.json"


def _sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(p) for p in text.split(",") if p.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected sizes like 12,20,30, got {text!r}") from None
    if not sizes or any(m < 1 for m in sizes):
        raise argparse.ArgumentTypeError(f"sizes must be positive integers, got {text!r}")
    return tuple(dict.fromkeys(sizes))


def _probability(text: str) -> float:
    try:
        p = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a probability, got {text!r}") from None
    if not 0.0 <= p <= 1.0:
        raise argparse.ArgumentTypeError(f"a probability must be in [0, 1], got {text}")
    return p


def _positive(text: str) -> int:
    n = _count(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {n}")
    return n


def add_parser(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = subparsers.add_parser(
        "batch",
        help="compare strategies over many scenes with a simulated human",
        description=(
            "Run strategies side by side over many scenes, a simulated human answering "
            "in natural language, and write results.json, results.csv, timings.json and plots."
        ),
    )
    p.add_argument("--scenes", type=_positive, metavar="K", help="random scenes per size")
    p.add_argument(
        "--objects", type=_sizes, default=(12, 20, 30), metavar="N,N,...",
        help="scene sizes (default 12,20,30)",
    )  # fmt: skip
    p.add_argument(
        "--strategies", default=None, metavar="LIST",
        help="comma-separated strategy names, or 'all' (the paper's four plus ours); "
        "default: proposed,infogain,unambiguity,random",
    )  # fmt: skip
    p.add_argument("--seed", type=_count, default=0, metavar="S",
                   help="first scene seed: scenes S..S+K-1 for every size (default 0)")  # fmt: skip
    init = p.add_mutually_exclusive_group()
    init.add_argument(
        "--initial", type=_count, default=None, metavar="K",
        help="the robot knows K objects of each scene at the start (default 4)",
    )  # fmt: skip
    init.add_argument(
        "--knows", default=None, metavar="LABELS",
        help='initial knowledge as labels, e.g. "pink star, green arrow"',
    )  # fmt: skip
    p.add_argument(
        "--jobs", type=_positive, default=None, metavar="J",
        help="worker processes (default 1; with --executor dask: the LocalCluster's workers, "
        "default one per CPU)",
    )  # fmt: skip
    p.add_argument(
        "--executor", choices=("process", "dask"), default="process",
        help="where the scenes run: local worker processes (default), or a Dask cluster "
        "(needs pip install 'curiobot[dask]')",
    )  # fmt: skip
    p.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="with --executor dask: the scheduler to use (tcp://HOST:8786); "
        "without it a LocalCluster is started",
    )  # fmt: skip
    p.add_argument(
        "--shard", type=_shard, default=None, metavar="I/N",
        help="run every N-th scene, from the I-th (1-based); curiobot report merges the shards",
    )  # fmt: skip
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true",
                       help="continue the interrupted batch in --out, without redoing "
                       "finished scenes")  # fmt: skip
    again.add_argument("--force", action="store_true",
                       help="replace the results already in --out")  # fmt: skip
    p.add_argument(
        "--out", type=Path, default=Path(DEFAULT_OUT), metavar="DIR",
        help=f"where results.json, results.csv, timings.json, summary.md and the plots go "
        f"(default {DEFAULT_OUT})",
    )  # fmt: skip
    p.add_argument(
        "--structured", action="store_true",
        help="hand the oracle's meaning to the robot directly, bypassing the NLU",
    )  # fmt: skip
    p.add_argument("--noise", type=_probability, default=0.0, metavar="P",
                   help="the human gives a wrong label with probability P")  # fmt: skip
    p.add_argument("--dont-know", type=_probability, default=0.0, metavar="P",
                   help="the human says \"I don't know\" with probability P")  # fmt: skip
    p.add_argument("--guess-ambiguous", action="store_true",
                   help="when several objects fit, the human answers for one of them")  # fmt: skip
    p.add_argument("--reask", action="store_true",
                   help='after "which one?", ask about the same object again')  # fmt: skip
    p.add_argument(
        "--verify", choices=("auto", "on", "off"), default="auto",
        help="confirm every learned label with a second answer "
        "(auto: on when --noise or --guess-ambiguous is given)",
    )  # fmt: skip
    p.add_argument(
        "--semantics",
        choices=("paper", "human"),
        default="paper",
        help="reading of context: paper (default, the paper's) or human (clear only)",
    )
    p.add_argument(
        "--panel",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the simulated human reads as a panel of three person models "
        "(default: with --semantics human)",
    )
    p.add_argument(
        "--point", action="store_true",
        help="when no clear question is left, mark the object in the picture and ask about "
        "it (the simulated human answers about the marked object)",
    )  # fmt: skip
    p.add_argument("--max-level", type=int, choices=(1, 2, 3), default=3,
                   help="the most context a question may embed (default 3)")  # fmt: skip
    p.add_argument(
        "--features", type=_features, default=("color", "shape"), metavar="LIST",
        help="what the robot learns: color,shape (default) or color,shape,size",
    )  # fmt: skip
    p.add_argument("--log-dir", type=Path, default=None, metavar="DIR",
                   help="keep every run's event log (JSONL) here")  # fmt: skip
    p.add_argument("--bundled", action="store_true",
                   help="run the bundled scenes scene12, scene20 and scene30 instead")  # fmt: skip
    p.add_argument("--no-plots", action="store_true",
                   help="skip the figures (and remove those of an earlier batch)")  # fmt: skip
    add_figure_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.set_defaults(run=run)


def _shard(text: str) -> tuple[int, int]:
    from curiobot.chat.batch.store import parse_shard

    try:
        return parse_shard(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def strategies_from(text: str | None) -> tuple[str, ...]:
    from curiobot.chat.batch.config import OUR_STRATEGIES, PAPER_STRATEGIES

    if text is None:
        return PAPER_STRATEGIES
    names = tuple(dict.fromkeys(s.strip() for s in text.split(",") if s.strip()))
    if not names:
        raise UsageError("--strategies needs at least one name")
    if "all" in names:
        rest = tuple(n for n in names if n != "all")
        names = tuple(dict.fromkeys((*PAPER_STRATEGIES, *OUR_STRATEGIES, *rest)))
    return names


def config_from(args: argparse.Namespace):  # -> BatchConfig
    from curiobot.chat.batch.config import DEFAULT_INITIAL, BatchConfig
    from curiobot.scenes.bundled import PAPER_KNOWS

    knows = args.knows
    initial = DEFAULT_INITIAL if args.initial is None else args.initial
    if args.bundled and knows is None and args.initial is None:
        knows = PAPER_KNOWS
    if args.verify == "auto":
        verify = args.noise > 0 or args.guess_ambiguous
    else:
        verify = args.verify == "on"
    strategies = strategies_from(args.strategies)
    return options_of(
        BatchConfig, args, strategies=strategies, initial=initial, knows=knows, verify=verify
    )


def tasks_from(args: argparse.Namespace):  # -> list[SceneTask]
    from curiobot.chat.batch.config import bundled_tasks, random_tasks

    if args.bundled:
        if args.scenes is not None:
            raise UsageError("--bundled runs the three bundled scenes; leave out --scenes")
        tasks = bundled_tasks(args.seed, args.objects)
        if not tasks:
            raise UsageError("no bundled scene has that many objects (they have 12, 20 and 30)")
        return tasks
    if args.scenes is None:
        raise UsageError("give --scenes K (random scenes per size) or --bundled")
    from curiobot.scenes.generator import MAX_OBJECTS

    too_big = [m for m in args.objects if m > MAX_OBJECTS]
    if too_big:
        raise UsageError(f"--objects {too_big[0]} is above the maximum of {MAX_OBJECTS}")
    return random_tasks(args.objects, args.scenes, args.seed)


def run(args: argparse.Namespace) -> int:
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.strategies import get_strategy

    config = config_from(args)
    tasks = tasks_from(args)
    for name in config.strategies:
        try:
            get_strategy(name)
        except KnowledgeError as exc:
            raise UsageError(str(exc)) from None
    if args.scheduler is not None and args.executor != "dask":
        raise UsageError("--scheduler needs --executor dask")
    if args.scheduler is not None and args.jobs is not None:
        raise UsageError("--jobs does not apply with --scheduler: the cluster has its workers")
    if args.executor == "dask":
        from curiobot.chat.batch.executors import require_dask

        require_dask()
    settings = settings_from(args, config, tasks)
    if args.shard is not None:
        from curiobot.chat.batch.store import shard_tasks

        index, count = args.shard
        settings["shard"] = {"index": index, "count": count}
        tasks = shard_tasks(tasks, index, count)
        if not tasks:
            raise UsageError(f"shard {index}/{count} has no scenes: the batch has fewer")
    out: Path = args.out
    from curiobot.chat.batch.store import ready_folder

    ready_folder(out, "output directory")
    if args.log_dir is not None:
        ready_folder(args.log_dir, "--log-dir")
    from curiobot.chat import interrupts
    from curiobot.chat.batch.provenance import cpu_count, start_session
    from curiobot.chat.batch.store import STAGING_PREFIX, BatchFolder

    if args.jobs is None:
        args.jobs = cpu_count() if args.executor == "dask" and args.scheduler is None else 1
    argv = getattr(args, "argv", None)
    jobs = None if args.scheduler is not None else args.jobs  # a cluster has its own workers
    session = start_session(argv, executor=args.executor, jobs=jobs, scheduler=args.scheduler)
    folder = BatchFolder.open(out, settings, config.strategies, session,
                              force=args.force, resume=args.resume)  # fmt: skip
    try:
        interrupts.handle_sigterm()  # SIGTERM stops the batch like Ctrl-C (exit 143)
        staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out))
        try:
            return _run(args, config, tasks, out, staging, settings, folder)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        folder.close()


def settings_from(
    args: argparse.Namespace, config: BatchConfig, tasks: list[SceneTask]
) -> dict[str, object]:
    """results.json's settings: what decides the runs, never how or where they ran."""
    return {
        "scenes": None if args.bundled else args.scenes,
        "objects": sorted({t.objects for t in tasks}),
        "seed": args.seed,
        "bundled": args.bundled,
        **config.to_json(),
    }


def _earlier_outputs() -> tuple[str, ...]:
    """What a new batch clears from --out (runs.jsonl too, unless it resumes)."""
    from curiobot.chat.batch.plots import ALL_PLOT_FILES

    return (*OUTPUT_FILES, *ALL_PLOT_FILES, PARTIAL_FILE)


def _commit(written: list[Path], out: Path) -> list[Path]:
    """Move the staged outputs into `out`, results.json last (chat.batch.store.commit_staged)."""
    from curiobot.chat.batch.store import commit_staged

    return commit_staged(written, out)


def _keep_partial(
    out: Path,
    runs: list[RunResult],
    strategies: tuple[str, ...],
    total: int,
    settings: dict[str, object],
    signal_name: str,
) -> Path | None:
    """results.partial.json: the finished runs, plainly marked as an interrupted batch."""
    from curiobot.chat.batch.results import results_document, sort_runs
    from curiobot.chat.safeio import atomic_write_bytes

    doc = {
        "complete": False,
        "interrupted_by": signal_name,
        "runs_finished": len(runs),
        "runs_planned": total,
        **results_document(sort_runs(runs, strategies), settings),
    }
    path = out / PARTIAL_FILE
    try:
        atomic_write_bytes(path, (json.dumps(doc, indent=1) + "\n").encode("utf-8"))
    except OSError:
        return None
    return path


def _disk_refused(
    exc: OSError,
    out: Path,
    staging: Path,
    folder: BatchFolder,
    runs: list[RunResult],
    strategies: tuple[str, ...],
    total: int,
    settings: dict[str, object],
) -> int:
    """A write the disk refused: one line that says what is kept, and exit 1.

    The runs finished so far are all in runs.jsonl (each scene's were appended
    whole when it finished, and a torn last line is dropped on resume);
    results.partial.json is written too when there is room for it.
    """
    import errno

    from curiobot.chat.safeio import reason
    from curiobot.chat.sanitize import terminal_safe

    name = errno.errorcode.get(exc.errno or 0, "OSError")
    folder.interrupted(name)
    if exc.filename is None:
        failed = f"the results in {out}"
    else:
        path = Path(exc.filename)
        failed = str(out / path.name if staging in path.parents else path)
    kept = _keep_partial(out, runs, strategies, total, settings, name)
    if kept is not None:
        where = f"kept in {terminal_safe(str(kept))}"
    elif runs and (out / "runs.jsonl").exists():
        where = f"kept in {terminal_safe(str(out / 'runs.jsonl'))}"
    else:
        where = "nothing kept"
    print(
        f"curiobot: error: could not write {terminal_safe(failed)}: {reason(exc)}; "
        f"{len(runs)} of {total} runs finished, {where}; no results.json written; "
        "--resume continues it once there is room",
        file=sys.stderr,
    )
    return 1


def _run(
    args: argparse.Namespace,
    config: BatchConfig,
    tasks: list[SceneTask],
    out: Path,
    staging: Path,
    settings: dict[str, object],
    folder: BatchFolder,
) -> int:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from curiobot.chat import interrupts
    from curiobot.chat.batch.executors import execution
    from curiobot.chat.batch.report import write_outputs
    from curiobot.chat.batch.results import sort_runs
    from curiobot.chat.batch.runner import BatchRun, SceneOutcome, run_batch

    err = Console(stderr=True)
    total = len(tasks) * len(config.strategies)
    show = not args.quiet and err.is_terminal
    with Progress(
        TextColumn("[bold]batch"), BarColumn(), MofNCompleteColumn(), TextColumn("runs"),
        TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=True, disable=not show,
        auto_refresh=False,
    ) as bar:  # fmt: skip
        # No refresh thread (auto_refresh=False): worker processes are forked while
        # the bar is live, and a thread holding a lock at fork time can hang a child.
        earlier = folder.earlier_runs
        job = bar.add_task("runs", total=total, completed=len(earlier))
        finished: list[RunResult] = list(earlier)

        def advance(outcome: SceneOutcome) -> None:
            folder.append(outcome.runs)  # runs.jsonl, as each scene finishes
            finished.extend(outcome.runs)
            bar.advance(job, len(outcome.runs))
            bar.refresh()

        warning = folder.version_warning()
        if warning is not None:
            print(warning, file=sys.stderr)
        try:
            with execution(args.executor, jobs=args.jobs, scheduler=args.scheduler) as ex:
                # Only once the executor is up: a cluster that cannot be reached leaves DIR as is.
                folder.session.execution.update(ex.info)
                folder.start(_earlier_outputs())
                result = run_batch(
                    folder.remaining(tasks), config, jobs=args.jobs, log_dir=args.log_dir,
                    progress=advance, executor=ex.executor,
                )  # fmt: skip
            timings = {**result.timings, **ex.info, "runs_resumed": len(earlier)}
            result = BatchRun(tuple(sort_runs([*earlier, *result.runs], config.strategies)),
                              timings)  # fmt: skip
            staged = write_outputs(
                staging, result, config.strategies, settings, plots=not args.no_plots,
                formats=args.format, dpi=args.dpi,
                provenance=folder.provenance(len(result.runs) - len(earlier)),
            )  # fmt: skip
            written = _commit(staged, out)
        except KeyboardInterrupt as exc:
            bar.stop()
            name = interrupts.signal_name(exc)
            folder.interrupted(name)
            kept = _keep_partial(out, finished, config.strategies, total, settings, name)
            from curiobot.chat.sanitize import terminal_safe

            where = f"kept in {terminal_safe(str(kept))}" if kept is not None else "nothing kept"
            print(
                f"curiobot: interrupted by {name}: {len(finished)} of {total} runs finished, "
                f"{where}; no results.json written; --resume continues it",
                file=sys.stderr,
            )
            return interrupts.exit_status(exc)
        except OSError as exc:  # a full disk (ENOSPC), a file too large (EFBIG)
            bar.stop()
            return _disk_refused(exc, out, staging, folder, finished, config.strategies, total,
                                 settings)  # fmt: skip
    if not args.quiet:
        from curiobot.chat.batch.report import print_report, report_console
        from curiobot.chat.cli.output import PlainConsole

        # Piped: the tables as tab-separated lines (chat/cli/output.py).
        console = report_console() if sys.stdout.isatty() else PlainConsole(sys.stdout)
        print_report(console, result.runs, config.strategies)
        from curiobot.chat.sanitize import terminal_safe

        # --out is the user's, but it may hold escape codes like any name (shown, not obeyed).
        print(f"wrote {', '.join(terminal_safe(str(p)) for p in written)}", file=sys.stderr)
    return 0
