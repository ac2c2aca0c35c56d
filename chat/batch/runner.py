"""Running a batch: every strategy on every scene, the oracle answering.

One scene is one unit of work: it is generated (or loaded), rendered and
perceived from its pixels once, and then every strategy runs on that same
perceived scene, each in the one conversation loop of `chat.conversation`
with the simulated human as the human. Scenes are spread over worker
processes with `multiprocessing`; every random choice is seeded from the scene
seed (and the strategy), never from the process or the order of work, so the
results are the same for any number of processes.

Seeds (SeedSequence entropy, so that streams never overlap):
- initial subset: [scene seed, objects, INITIAL_STREAM]
- oracle: [scene seed, objects, crc32(strategy), ORACLE_STREAM] (chat.sim.oracle.oracle_rng)
- engine tie-breaks: the engine's own seed chain, from the scene seed.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.results import InitialKnowledge, RunResult
from curiobot.chat.conversation import Conversation, ConversationEngine, Human, Policy, Robot
from curiobot.chat.messages import QuestionRecord, Summary
from curiobot.chat.sim.human import SimulatedHuman

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from curiobot.core.answer import Answer
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.core.strategies import Strategy
    from curiobot.scenes.model import PerceivedScene, Scene

INITIAL_STREAM = 1

#: Replies the robot may fail to use before it gives up on a question. Batch
#: needs a limit: a reply the parser misreads would otherwise be re-asked forever.
MAX_UNUSABLE = 3


@dataclass(frozen=True, slots=True)
class PreparedScene:
    """A scene ready for runs: its truth, what the robot perceived, and how they pair up."""

    task: SceneTask
    truth: Scene
    perceived: PerceivedScene
    #: perceived id -> truth id
    to_truth: Mapping[int, int]
    seconds: float
    #: truth id -> every true feature label ({"color": ..., "shape": ..., "size": ...}).
    labels: Mapping[int, Mapping[str, str]]


def truth_scene(task: SceneTask) -> Scene:
    if task.scene == "random":
        from curiobot.scenes.generator import scene_for_seed

        return scene_for_seed(task.objects, task.seed)
    from curiobot.scenes.bundled import load_bundled

    return load_bundled(task.scene)


def prepare(task: SceneTask, truth: Scene | None = None) -> PreparedScene:
    """Generate (or load) the truth scene, render it, and perceive it from its pixels.

    `truth`, when given, is the scene itself (a researcher's own, chat.batch.api).
    """
    from curiobot.scenes.perception import match_truth, perceive
    from curiobot.scenes.render import render
    from curiobot.scenes.sizes import truth_sizes

    started = time.perf_counter()
    if truth is None:
        truth = truth_scene(task)
    perceived = perceive(render(truth))
    to_truth = match_truth(perceived, truth)
    labels = {
        o.id: {"color": o.color, "shape": o.shape, "size": size}
        for o, size in zip(truth.objects, truth_sizes(truth), strict=True)
    }
    seconds = time.perf_counter() - started
    return PreparedScene(task, truth, perceived, to_truth, seconds, labels)


def initial_objects(
    prepared: PreparedScene, k: int, features: Sequence[str] = ("color", "shape")
) -> dict[int, Answer]:
    """The k scene objects the robot knows at the start, drawn from the scene seed.

    Returned as perceived id -> Answer with the object's true label of every
    feature: the robot is told the labels, it does not read them from ground truth.
    """
    from curiobot.core.answer import Answer

    task = prepared.task
    objs = sorted(prepared.truth.objects, key=lambda o: o.id)
    k = max(0, min(k, len(objs)))
    rng = np.random.default_rng(np.random.SeedSequence([task.seed, task.objects, INITIAL_STREAM]))
    chosen = sorted(int(i) for i in rng.choice(len(objs), size=k, replace=False))
    truth_ids = {objs[i].id for i in chosen}
    out: dict[int, Answer] = {}
    for pid, tid in prepared.to_truth.items():
        if tid in truth_ids:
            out[pid] = Answer.of(**{f: prepared.labels[tid][f] for f in features})
    return out


def initial_kb(prepared: PreparedScene, config: BatchConfig) -> KnowledgeBase:
    from curiobot.core.features import features_named
    from curiobot.core.knowledge import KnowledgeBase

    features = features_named(config.features)
    if config.knows is not None:
        return KnowledgeBase.from_scene(prepared.perceived, features=features, knows=config.knows)
    known = initial_objects(prepared, config.initial, config.features)
    return KnowledgeBase.from_scene(prepared.perceived, features=features, known_objects=known)


def wrong_labels(kb: KnowledgeBase, prepared: PreparedScene) -> int:
    """Objects whose final labels disagree with ground truth.

    An object counts once when one of its feature labels or its object label
    is known and differs from the truth; unknown labels are not wrong (they
    show as incomplete runs instead).
    """
    from curiobot.core.features import compose

    wrong = 0
    for pid, tid in prepared.to_truth.items():
        truth = prepared.labels[tid]
        given = [(f.name, kb.feature_label(pid, f.name)) for f in kb.features]
        label = kb.label_of(pid)
        composed = compose(kb.features, [truth[f.name] for f in kb.features])
        if any(g is not None and g != truth[name] for name, g in given) or (
            label is not None and label != composed
        ):
            wrong += 1
    return wrong


def log_name(task: SceneTask, strategy: str) -> str:
    scene = f"random{task.objects}" if task.scene == "random" else task.scene
    return f"{scene}_seed{task.seed}_{strategy}.jsonl"


def write_log(path: Path, records: Sequence[QuestionRecord]) -> None:
    from curiobot.chat.safeio import atomic_write_bytes

    # Atomic: a batch stopped mid-write leaves no log that looks whole and is not.
    text = "".join(json.dumps(r.to_json()) + "\n" for r in records)
    atomic_write_bytes(path, text.encode("utf-8"))


@dataclass(frozen=True, slots=True)
class SceneOutcome:
    """What one scene gives back from a worker: its runs and how long they took."""

    task: SceneTask
    runs: tuple[RunResult, ...]
    prepare_seconds: float
    run_seconds: Mapping[str, float]


class _OfResult:
    """A figure of a run, read from its result (`played.questions` is `played.result.questions`)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, played: Played, owner: type | None = None) -> Any:
        return getattr(played.result, self.name)


@dataclass(frozen=True, slots=True)
class Played:
    """One finished conversation: its result, and the final knowledge (for tests and tools)."""

    result: RunResult
    kb: KnowledgeBase
    human: Human
    records: tuple[QuestionRecord, ...]
    summary: Summary

    questions = _OfResult()
    lower_bound = _OfResult()
    wrong_labels = _OfResult()
    complete = _OfResult()


def run_one(
    prepared: PreparedScene,
    strategy: str,
    config: BatchConfig,
    *,
    parser: Any = None,
    log_dir: Path | None = None,
) -> RunResult:
    """One conversation: `strategy` on one prepared scene, the oracle answering."""
    return play(prepared, strategy, config, parser=parser, log_dir=log_dir).result


def play(
    prepared: PreparedScene,
    strategy: str | Strategy,
    config: BatchConfig,
    *,
    parser: Any = None,
    log_dir: Path | None = None,
    human: Callable[[Scene], Human] | None = None,
) -> Played:
    """`run_one`, keeping the final knowledge base, the human and the question records.

    `strategy` may also be a strategy function; `human`, when given, builds the
    human from the truth scene instead of the configured oracle.
    """
    from curiobot.chat.sim.oracle import Oracle, oracle_rng
    from curiobot.chat.sim.readers import DEFAULT_PANEL
    from curiobot.core.bound import lower_bound
    from curiobot.core.engine import Engine

    task = prepared.task
    kb = initial_kb(prepared, config)
    initial = InitialKnowledge.from_summary(kb.initial_summary())
    bound = lower_bound(kb)
    core_engine = Engine(
        kb, strategy, seed=task.seed, max_level=config.max_level, reading=config.semantics
    )
    engine: ConversationEngine = core_engine
    describable = None
    if config.semantics == "human":
        from curiobot.core.readings.human import describable_objects

        describable = describable_objects(kb)
        bound_describable = lower_bound(kb, objects=describable)
    name = strategy if isinstance(strategy, str) else core_engine.strategy_name
    verifier = None
    if config.verify:
        from curiobot.chat.batch.verify import VerifyingEngine

        engine = verifier = VerifyingEngine(core_engine, max_level=config.max_level)
    speaker: Human
    if human is None:
        oracle = Oracle(
            prepared.truth,
            oracle_rng(task.seed, task.objects, name),
            noise=config.noise,
            dont_know=config.dont_know,
            guess_ambiguous=config.guess_ambiguous,
            panel=DEFAULT_PANEL if config.uses_panel else None,
            features=config.features,
        )
        marked = prepared.to_truth if config.point else None
        speaker = SimulatedHuman(oracle, structured=config.structured, marked=marked)
    else:
        speaker = human(prepared.truth)
    conversation = Conversation(
        Robot(engine, None if config.structured else parser),
        # The noise policy, not a confirmation, checks answers in batch mode.
        policy=Policy(
            reask=config.reask, max_unusable=MAX_UNUSABLE, confirm=False, point=config.point
        ),
    )
    summary = conversation.run(speaker)
    records = tuple(conversation.records)
    if log_dir is not None:
        write_log(log_dir / log_name(task, name), records)
    result = RunResult(
        scene=task.scene,
        scene_seed=task.seed,
        objects=task.objects,
        strategy=name,
        initial=initial,
        questions=summary.questions,
        ambiguous=summary.ambiguous,
        dont_know=summary.dont_know,
        complete=summary.complete,
        stop_reason=summary.stop_reason,
        lower_bound=bound,
        wrong_labels=wrong_labels(kb, prepared),
        conflicts=len(kb.conflicts),
        unusable=summary.unusable_replies,
        curve=summary.curve,
        verifications=0 if verifier is None else verifier.posed,
        relabeled=0 if verifier is None else verifier.relabeled,
        unverified=0 if verifier is None else verifier.unverified,
        indescribable=None
        if describable is None
        else tuple(sorted(prepared.to_truth[i] for i in engine.indescribable())),
        describable_bound=None if describable is None else bound_describable,
        pointed=summary.pointed if config.point else None,
    )
    return Played(result, kb, speaker, records, summary)


def run_scene(task: SceneTask, config: BatchConfig, log_dir: Path | None = None) -> SceneOutcome:
    """Every strategy of the config on one scene."""
    prepared = prepare(task)
    parser = None
    if not config.structured:
        from curiobot.nlu import load_parser

        parser = load_parser()
    runs: list[RunResult] = []
    seconds: dict[str, float] = {}
    for strategy in config.strategies:
        started = time.perf_counter()
        runs.append(run_one(prepared, strategy, config, parser=parser, log_dir=log_dir))
        seconds[strategy] = time.perf_counter() - started
    return SceneOutcome(task, tuple(runs), prepared.seconds, seconds)


# --------------------------------------------------------------------------- processes


def _worker_init() -> None:
    """Keep each worker to one BLAS thread: two processes on two cores, not 2 x N threads.

    OpenCV's thread count is left alone on purpose: in a forked child,
    cv2.setNumThreads waits for the parent's pool threads, which do not exist
    there, and hangs.

    Signals: a worker leaves Ctrl-C to the parent, dies on the SIGTERM of the
    pool's terminate, and dies with the parent (chat.interrupts).
    """
    from curiobot.chat.interrupts import worker_signals

    worker_signals()
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def _run_packed(args: tuple[SceneTask, BatchConfig, Path | None]) -> SceneOutcome:
    return run_scene(*args)


def iter_outcomes(
    tasks: Sequence[SceneTask],
    config: BatchConfig,
    *,
    jobs: int = 1,
    log_dir: Path | None = None,
    executor: Executor | None = None,
) -> Iterator[SceneOutcome]:
    """Scene outcomes as they finish (order not fixed; sort the runs afterwards).

    On `executor` (any concurrent.futures executor) when one is given, else on
    `jobs` forked processes (chat.batch.executors).
    """
    work = [(t, config, log_dir) for t in tasks]
    if executor is not None:
        from curiobot.chat.batch.executors import iter_on_executor

        yield from iter_on_executor(executor, _run_packed, work)
        return
    if jobs <= 1 or len(tasks) <= 1:
        for item in work:
            yield _run_packed(item)
        return
    import multiprocessing as mp

    # fork shares the loaded spaCy pipeline and OpenCV with the workers (start-up
    # in each spawned process would cost about a second); elsewhere, spawn.
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    ctx = mp.get_context(method)
    if method == "fork" and not config.structured:
        from curiobot.nlu import load_parser

        load_parser()
    from curiobot.chat.interrupts import deferred

    # Signals are held while the workers are forked, so that none arrives before a
    # worker has set up its own handling (its initializer unblocks them).
    with deferred():
        pool = ctx.Pool(processes=min(jobs, len(tasks)), initializer=_worker_init)
    with pool:
        yield from pool.imap_unordered(_run_packed, work, chunksize=1)


@dataclass(frozen=True, slots=True)
class BatchRun:
    """A finished batch: the runs in canonical order, and where the time went."""

    runs: tuple[RunResult, ...]
    timings: Mapping[str, Any]


def run_batch(
    tasks: Sequence[SceneTask],
    config: BatchConfig,
    *,
    jobs: int = 1,
    log_dir: Path | None = None,
    progress: Callable[[SceneOutcome], None] | None = None,
    executor: Executor | None = None,
) -> BatchRun:
    """Run every strategy on every scene; `progress` is called once per finished scene.

    The scenes run on `executor` (any concurrent.futures executor) when given,
    else on `jobs` local processes; the runs are the same either way.
    """
    from curiobot.chat.batch.results import sort_runs
    from curiobot.core.strategies import get_strategy

    for name in config.strategies:
        get_strategy(name)  # an unknown name fails before any work starts
    if log_dir is not None:
        log_dir.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    outcomes: list[SceneOutcome] = []
    # closing(): an interrupt in `progress` must still end the pool (its workers) at once.
    stream = iter_outcomes(tasks, config, jobs=jobs, log_dir=log_dir, executor=executor)
    with contextlib.closing(stream):
        for outcome in stream:
            outcomes.append(outcome)
            if progress is not None:
                progress(outcome)
    wall = time.perf_counter() - started
    runs = sort_runs((r for o in outcomes for r in o.runs), config.strategies)
    per_strategy = {
        s: round(sum(o.run_seconds.get(s, 0.0) for o in outcomes), 4) for s in config.strategies
    }
    timings = {
        "wall_seconds": round(wall, 4),
        "jobs": jobs,
        "scenes": len(tasks),
        "runs": len(runs),
        "prepare_seconds": round(sum(o.prepare_seconds for o in outcomes), 4),
        "strategy_seconds": per_strategy,
        "per_scene": [
            {
                "scene": o.task.scene,
                "objects": o.task.objects,
                "scene_seed": o.task.seed,
                "prepare_seconds": round(o.prepare_seconds, 4),
                "run_seconds": {k: round(v, 4) for k, v in o.run_seconds.items()},
            }
            for o in sorted(outcomes, key=lambda o: (o.task.objects, o.task.scene, o.task.seed))
        ],
    }
    return BatchRun(tuple(runs), timings)
