"""A chat session, built from the command-line options of `curiobot chat`.

`build_session` turns `ChatOptions` into the parts of one conversation: the
truth scene (bundled, a file, or generated) rendered to pixels and perceived
(the robot always perceives from pixels, never reads labels), the knowledge
base (with --knows, --features and whatever a --kb file remembers), the
engine, the conversation and its observers (display, knowledge saver, event
log, and any extra ones handed in, such as a transcript recorder), and the
human who steps it (keyboard, pipe or the --oracle demo).

Everything a user can get wrong is checked first and cheaply, before OpenCV
and spaCy load: conflicting options, an unreadable or corrupt --kb file, a log
that cannot be opened, an unknown strategy. Each is a one-line error.
"""

from __future__ import annotations

import math
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from curiobot.chat.conversation import Conversation, Observer, Policy, Robot
from curiobot.chat.errors import UsageError
from curiobot.scenes.bundled import PAPER_KNOWS

if TYPE_CHECKING:
    import numpy as np

    from curiobot.chat.conversation import ConversationEngine, Human
    from curiobot.chat.messages import Summary
    from curiobot.chat.outputs import HeldFiles, SessionFiles
    from curiobot.chat.persistence import EventLog, KnowledgeSaver
    from curiobot.chat.safeio import FileUse
    from curiobot.chat.study.session import StudySession
    from curiobot.chat.ui.display import Display
    from curiobot.chat.ui.views import SceneView
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.core.memory import Memory
    from curiobot.nlu import Parse, Parser
    from curiobot.scenes.model import PerceivedScene, Scene

#: The features a session learns without --features: the paper's color and shape.
DEFAULT_FEATURES: tuple[str, ...] = ("color", "shape")
#: Seconds between the simulated human's turns in a terminal, so a viewer can follow.
ORACLE_PACE = 0.8
#: The longest --pace: beyond a minute between turns a demo is not a demo.
MAX_PACE = 60.0


@dataclass(frozen=True, slots=True)
class ChatOptions:
    """The options of `curiobot chat`, checked for consistency."""

    scene: str | None = None
    image: Path | None = None
    objects: int | None = None
    seed: int | None = None
    knows: str = PAPER_KNOWS
    strategy: str = "proposed"
    #: The features the robot learns (core.features.FEATURES): size too, with "size".
    features: tuple[str, ...] = DEFAULT_FEATURES
    #: The reading of context (core.readings): "human" asks only clear questions.
    semantics: str = "human"
    kb: Path | None = None
    log: Path | None = None
    oracle: bool = False
    study: bool = False
    point: bool = False
    png: Path | None = None
    max_level: int = 3
    reask: bool = True
    #: Confirm every learned label with a yes/no verification question (the batch
    #: noise policy, chat.batch.verify), for a teacher who may slip.
    verify: bool = False
    #: Mark the object in the picture when words fail (--no-point turns it off).
    pointing: bool = True
    #: Draw in color (--no-color and NO_COLOR turn it off: the scene is listed as text).
    color: bool = True
    #: Seconds between --oracle turns; None picks ORACLE_PACE in a terminal, 0 in a pipe.
    pace: float | None = None
    #: --study's participant, condition, intro text and log folder (chat.study.session).
    participant: str | None = None
    condition: str | None = None
    intro: Path | None = None
    study_dir: Path | None = None

    def __post_init__(self) -> None:
        sources = [o for o in ("scene", "image", "objects") if getattr(self, o) is not None]
        if len(sources) > 1:
            raise UsageError(f"choose one of --scene, --image and --objects, not {sources}")
        if self.seed is not None and self.objects is None:
            raise UsageError("--seed needs --objects N (it seeds the generated scene)")
        if self.oracle and self.image is not None:
            raise UsageError("--oracle needs the scene's ground truth: use --scene or --objects")
        if not 1 <= self.max_level <= 3:
            raise UsageError(f"--max-level must be 1, 2 or 3, not {self.max_level}")
        if self.pace is not None and not (math.isfinite(self.pace) and 0 <= self.pace <= MAX_PACE):
            raise UsageError(f"--pace must be a number of seconds from 0 to {MAX_PACE:g}")
        if self.seed is not None and self.seed < 0:
            raise UsageError(f"--seed must not be negative, got {self.seed}")
        from curiobot.chat.study.session import check_study_options
        from curiobot.core.errors import KnowledgeError
        from curiobot.core.features import features_named

        check_study_options(study=self.study, participant=self.participant,
                            condition=self.condition, intro=self.intro,
                            study_dir=self.study_dir, log=self.log)  # fmt: skip
        try:
            features_named(self.features)
        except KnowledgeError as exc:
            raise UsageError(f"--features: {exc}") from None


@dataclass(frozen=True, slots=True)
class LoadedScene:
    """What the session looks at: pixels, what perception made of them, and the truth if known."""

    image: np.ndarray
    perceived: PerceivedScene
    truth: Scene | None
    source: str
    seed: int


@dataclass(frozen=True, slots=True)
class SessionContext:
    """What an extra observer (e.g. a transcript recorder) may need to build itself."""

    options: ChatOptions
    scene: LoadedScene
    kb: KnowledgeBase
    session_id: str


#: Builds one extra observer for a session; see `build_session(extra_observers=...)`.
ObserverFactory = Callable[[SessionContext], Observer]


@dataclass
class ChatSession:
    """A ready conversation, the human who steps it, and the parts the command needs after it."""

    options: ChatOptions
    conversation: Conversation
    human: Human
    display: Display
    saver: KnowledgeSaver
    log: EventLog | None
    session_id: str
    parser: BackgroundParser | None = None
    #: One line for each thing the session could not save (empty when all was saved).
    lost: list[str] = field(default_factory=list)
    #: The study side of a --study session: its intro and start row (chat.study.session).
    study: StudySession | None = None
    #: The locks this session holds on its outputs (chat.outputs), released at its end.
    held: HeldFiles | None = None

    def run(self) -> Summary:
        """Show the scene, talk until done or the person leaves, say where knowledge went.

        Whatever way it ends (an interrupt too), the last lines tell the truth
        about the knowledge file and the log; `lost` lists what was not saved.
        """
        self.display.start()
        if self.options.study:
            self.display.notice(f"Session: {self.session_id}")
        if self.parser is not None:
            self.parser.start()  # spaCy loads while the person reads the first question
        try:
            if self.study is not None and not self.study.begin(
                self.conversation, self.human, self.display.notice
            ):
                assert self.conversation.summary is not None  # left at the intro
                return self.conversation.summary
            return self.conversation.run(self.human)
        finally:
            from curiobot.chat.interrupts import deferred

            try:
                # A second signal waits until every file is kept and the end said truly.
                with deferred():
                    self._keep_files()
                    self._report_files()
            finally:
                try:
                    if self.parser is not None:
                        self.parser.wait()  # never leave the interpreter with an import half done
                finally:
                    self.saver.close()
                    if self.held is not None:
                        self.held.release()
                    from curiobot.chat.safeio import remove_temporary

                    remove_temporary()

    def _keep_files(self) -> None:
        """Write whatever the end of the conversation did not (an interrupt can cut it off)."""
        self.saver.keep(self.conversation)
        if self.log is not None:
            self.log.close()
        for observer in self.conversation.observers:
            keep = getattr(observer, "keep_files", None)  # e.g. the --record transcript
            if keep is not None:
                keep(self.conversation)

    def _report_files(self) -> None:
        from curiobot.chat.ui import text as ui_text

        kb = self.options.kb
        if kb is not None and self.saver.unsaved:
            labels = self.saver.unsaved_labels()
            reason = self.saver.failure
            if labels:
                what = ", ".join(labels)
                line = ui_text.line("kb_not_saved", path=kb, labels=what, reason=reason)
            else:
                line = ui_text.line("kb_not_saved_removal", path=kb, reason=reason)
            self.lost.append(line)
            self.display.notice(line)
            recovered = self.saver.recover(self.conversation, self.session_id)
            if recovered is not None:
                self.display.notice(ui_text.line("kb_recovery", path=recovered, kb=kb))
        elif kb is not None and kb.exists():
            self.display.notice(ui_text.line("kb_saved_at_end", path=kb))
        for observer in self.conversation.observers:
            lost = getattr(observer, "lost_lines", None)  # e.g. the --record transcript
            for line in [] if lost is None else lost():
                self.lost.append(line)
                self.display.notice(line)
        if self.log is not None and self.log.unwritten:
            n = self.log.unwritten
            line = ui_text.line(
                "log_not_written",
                path=self.log.path,
                n=n,
                plural="" if n == 1 else "s",
                reason=self.log.failure,
            )
            self.lost.append(line)
            self.display.notice(line)


class BackgroundParser:
    """The reply parser, loaded on a thread so that the first question need not wait for spaCy.

    Loading spaCy's pipeline is most of the chat's start-up time, and nothing
    needs it before the first reply. A person takes seconds to read the scene
    and the question, which hides the load entirely; a piped reply that comes
    at once simply waits for it in `parse`. spaCy is still imported once.
    """

    def __init__(self, load: Callable[[], Parser]) -> None:
        self._load = load
        self._parser: Parser | None = None
        self._error: BaseException | None = None
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def start(self) -> None:
        with self._lock:
            if self._thread is None:
                self._thread = threading.Thread(
                    target=self._run, name="curiobot-nlu-load", daemon=True
                )
                self._thread.start()

    def _run(self) -> None:
        try:
            self._parser = self._load()
        except BaseException as exc:  # handed to the thread that needs the parser
            self._error = exc

    def wait(self) -> None:
        """Block until the load has finished (or failed)."""
        self.start()
        assert self._thread is not None
        self._thread.join()

    def ready(self) -> Parser:
        self.wait()
        if self._error is not None:
            raise self._error
        assert self._parser is not None
        return self._parser

    def parse(self, text: str, expect: str | None = None, question: str | None = None) -> Parse:
        return self.ready().parse(text, expect=expect, question=question)


# --------------------------------------------------------------------------- building


def build_session(
    options: ChatOptions,
    *,
    stdin: IO[bytes],
    stdout: IO[str],
    interactive: bool,
    extra_observers: Sequence[ObserverFactory] = (),
    clock: Callable[[], float] = time.time,
    outputs: Sequence[FileUse] = (),
) -> ChatSession:
    """Everything one `curiobot chat` needs, checked before anything is shown.

    `outputs` names files that extra observers write (--record), so that no
    output can overwrite an input or another output.
    """
    from curiobot.chat.persistence import (
        KnowledgeFile,
        check_fits,
        check_writable_target,
        read_knowledge_file,
    )

    session_id = uuid.uuid4().hex[:12]
    # Cheap checks first: a corrupt --kb must stop us before it could be overwritten.
    intro = None
    if options.study:
        from curiobot.chat.study.session import read_intro, study_log_path

        intro = None if options.intro is None else read_intro(options.intro)
        if options.log is None:  # one file per session, in the study folder
            log = study_log_path(options.study_dir, options.participant, options.condition,
                                 session_id)  # fmt: skip
            options = replace(options, log=log, study_dir=None)
    files = session_files(options, outputs, session_id)
    files.check()  # no output is an input or another output
    if options.kb is not None:
        read_knowledge_file(options.kb)
        check_writable_target(options.kb, "knowledge file")
    if options.log is not None:
        check_writable_target(options.log, "log file")
    _check_strategy(options.strategy)

    # Locked before the slow part, so that a second session on the file is refused at once.
    kb_file = KnowledgeFile.open(options.kb) if options.kb is not None else None
    held = None
    try:
        held = files.hold()  # every other output, for the whole session
        scene = load_scene_for_chat(options)
        memory: Memory | None = None if kb_file is None else kb_file.memory
        if memory is not None and options.kb is not None:
            check_fits(memory, options.kb, scene.perceived)
        parts = (options, scene, memory, kb_file, session_id, files)
        session = _assemble(*parts, stdin, stdout, interactive, extra_observers, clock)
        session.held = held
        if options.study and session.log is not None:
            from curiobot.chat.study.session import study_session

            session.study = study_session(  # the log is a StudyLog (see _assemble)
                SessionContext(options, scene, session.conversation.engine.kb, session_id),
                session.log,  # type: ignore[arg-type]
                intro,
            )
        return session
    except BaseException:
        if held is not None:
            held.release()
        if kb_file is not None:
            kb_file.close()
        raise


def session_files(
    options: ChatOptions, outputs: Sequence[FileUse], session_id: str
) -> SessionFiles:
    """Every file the session reads and writes (chat.outputs), before it starts.

    `outputs` are the files extra observers write (--record and its knowledge
    copy). Inputs come before the outputs that could destroy them, so that a
    refusal names the output (`--png S.json is the same file as --scene S.json`).
    """
    from curiobot.chat.outputs import SessionFiles
    from curiobot.chat.safeio import FileUse, check_output_path, scratch_path

    uses: list[FileUse] = []
    if options.kb is not None:  # locked by chat.persistence's KnowledgeFile itself
        uses.append(FileUse("--kb", options.kb, written=True, guard="none"))
    if options.scene is not None and Path(options.scene).exists():
        uses.append(FileUse("--scene", Path(options.scene), written=False))
    if options.image is not None:
        uses.append(FileUse("--image", options.image, written=False))
    if options.intro is not None:
        uses.append(FileUse("--intro", options.intro, written=False))
    if options.log is not None:  # appended to: other sessions may share it
        uses.append(FileUse("--log", options.log, written=True, guard="check"))
    if options.png is not None:
        check_output_path(options.png, "picture", make_parents=True)
        uses.append(FileUse("--png", options.png, written=True))
        uses.append(FileUse("--png (labeled copy)", _known_png(options.png), written=True))
        uses.append(FileUse("--png (marked copy)", _pointed_png(options.png), written=True))
    else:  # the session's private temp folder (_scene_view)
        scratch = scratch_path(session_id)
        for name in _SCRATCH_PICTURES:
            uses.append(FileUse("picture", scratch / name, written=True, guard="none"))
    uses.extend(outputs)
    return SessionFiles(tuple(uses))


#: The pictures of a session without --png, in its temp folder: scene, labeled, marked.
_SCRATCH_PICTURES = ("scene.png", "known.png", "marked.png")


def _known_png(png: Path) -> Path:
    return png.with_name(png.stem + "-known.png")


def _pointed_png(png: Path) -> Path:
    return png.with_name(png.stem + "-marked.png")


def _assemble(
    options: ChatOptions,
    scene: LoadedScene,
    memory: Memory | None,
    kb_file: Any,
    session_id: str,
    files: SessionFiles,
    stdin: IO[bytes],
    stdout: IO[str],
    interactive: bool,
    extra_observers: Sequence[ObserverFactory],
    clock: Callable[[], float],
) -> ChatSession:
    from curiobot.chat.persistence import EventLog, KnowledgeSaver

    kb = knowledge_base(scene.perceived, options, memory)
    from curiobot.core.engine import Engine

    engine = Engine(
        kb,
        options.strategy,
        seed=scene.seed,
        max_level=options.max_level,
        reading=options.semantics,
    )
    conversing: ConversationEngine = engine
    if options.verify:
        from curiobot.chat.batch.verify import VerifyingEngine

        conversing = VerifyingEngine(engine, max_level=options.max_level)
    from curiobot.nlu import load_parser

    parser = BackgroundParser(load_parser)
    robot = Robot(conversing, parser)  # type: ignore[arg-type]  # a Parser once loaded

    view = _scene_view(scene, options, interactive, session_id)
    display = _display(view, options, interactive, stdout)
    saver = KnowledgeSaver(kb_file, files=files)
    log_type = EventLog
    if options.study:
        from curiobot.chat.study.log import StudyLog

        log_type = StudyLog  # session start and end rows around the questions
    log = (
        log_type(options.log, study=options.study, session_id=session_id, notice=display.notice)
        if options.log
        else None
    )
    context = SessionContext(options, scene, kb, session_id)
    observers: list[Observer] = [display, saver]
    if log is not None:
        observers.append(log)
    # Extra observers (a transcript recorder, ...) plug in here, after the built-in ones.
    observers.extend(factory(context) for factory in extra_observers)

    policy = Policy(reask=options.reask, point=options.pointing)
    conversation = Conversation(robot, observers, policy, clock=clock)
    display.bind(conversation)
    human = _human(options, scene, interactive, stdin, display, conversation)
    return ChatSession(options, conversation, human, display, saver, log, session_id, parser)


def _check_strategy(name: str) -> None:
    from curiobot.core.strategies import get_strategy

    get_strategy(name)  # raises KnowledgeError naming the known strategies


def knowledge_base(
    perceived: PerceivedScene, options: ChatOptions, memory: Memory | None
) -> KnowledgeBase:
    """The knowledge base of a session: --features, --knows and what a --kb file remembers."""
    from curiobot.core.features import features_named
    from curiobot.core.knowledge import KnowledgeBase

    return KnowledgeBase.from_scene(
        perceived, features=features_named(options.features), knows=options.knows, memory=memory
    )


def load_scene_for_chat(options: ChatOptions) -> LoadedScene:
    """The scene a chat looks at, as pixels and as the robot perceives them.

    A truth scene (bundled, file or generated) is rendered and perceived, so
    the robot sees exactly what it would see in a picture; --image is perceived
    as it is, and has no truth (no --oracle).
    """
    from curiobot.scenes.model import PerceivedScene
    from curiobot.scenes.perception import perceive, perceive_file, read_image
    from curiobot.scenes.render import render

    if options.image is not None:
        perceived = perceive_file(options.image)  # its errors name the file
        image = read_image(options.image)
        return LoadedScene(image, perceived, None, options.image.name, 0)

    truth: Any
    if options.objects is not None:
        from curiobot.scenes.generator import scene_for_seed

        seed = 0 if options.seed is None else options.seed
        truth = scene_for_seed(options.objects, seed)
        source = f"generated scene ({options.objects} objects, seed {seed})"
    else:
        from curiobot.scenes.bundled import BUNDLED, DEFAULT_SCENE, load_bundled

        name = options.scene or DEFAULT_SCENE
        if options.scene is None or (name in BUNDLED and not Path(name).exists()):
            truth = load_bundled(name)
            source = f"bundled {name}"
        else:
            truth = load_scene_file(name)
            source = Path(name).name
            if isinstance(truth, PerceivedScene):
                raise UsageError(
                    f"{name} is a perceived scene; chat needs a truth scene or an --image"
                )
    image = render(truth)
    perceived = perceive(image)
    seed = truth.seed if truth.seed is not None else 0
    return LoadedScene(image, perceived, truth, source, seed)


def load_scene_file(name: str | Path) -> Scene | PerceivedScene:
    """`scenes.model.load_scene`, with JSON nested too deeply for the parser as a SceneError."""
    from curiobot.scenes.model import SceneError, load_scene

    try:
        return load_scene(name)
    except RecursionError:
        raise SceneError(f"scene file {name} is nested too deeply to be a scene") from None


def _scene_view(
    scene: LoadedScene, options: ChatOptions, interactive: bool, session_id: str
) -> SceneView:
    """Where the PNGs go: --png and its siblings if given, else a private temp dir.

    The scene's picture is always written and its path printed, in a pipe too
    (`| tee`), so that the person can open it. The temp dir goes at exit, so
    scripts and tests leave nothing behind; --png keeps the pictures.
    """
    from curiobot.chat.safeio import make_parent, reason, remove_stale_scratch, scratch_folder
    from curiobot.chat.ui.views import SceneView
    from curiobot.scenes.model import SceneError

    temporary = options.png is None
    if temporary:
        remove_stale_scratch()  # the folders of sessions killed outright (SIGKILL)
        # Marked as ours and removed when the program ends: one per session would pile up.
        scratch = scratch_folder(session_id)
        png, known, pointed = (scratch / name for name in _SCRATCH_PICTURES)
    else:
        assert options.png is not None
        png, known, pointed = options.png, _known_png(options.png), _pointed_png(options.png)
    view = SceneView(
        scene.image,
        scene.perceived,
        scene.source,
        png,
        known,
        options.point,
        grid=True,  # the chat's questions name the 3 x 3 regions
        pointed_png=pointed,
        temporary=temporary,
    )
    if png is not None:
        from curiobot.scenes.render import write_png

        make_parent(png, "picture")
        try:
            write_png(view.picture(), png)
        except OSError as exc:
            raise UsageError(f"cannot write picture {png}: {reason(exc)}") from None
        except SceneError as exc:
            raise UsageError(f"cannot write picture {png}: {exc}") from None
    return view


def _display(view: SceneView, options: ChatOptions, interactive: bool, stdout: IO[str]) -> Display:
    from curiobot.chat.ui.display import Display
    from curiobot.chat.ui.render import PlainDisplay, Renderer, RichDisplay

    renderer: Renderer
    if not interactive:
        renderer = PlainDisplay(stdout)
    else:
        from rich.console import Console

        no_color = not options.color or None  # None: rich reads NO_COLOR itself
        console = Console(file=stdout, highlight=False, no_color=no_color)
        if console.color_system is not None and not console.no_color:
            # The drawing needs 24-bit color; rich only guesses it from $COLORTERM.
            console = Console(file=stdout, highlight=False, color_system="truecolor")
        color = console.color_system is not None and not console.no_color
        graphics = False
        if color:
            from curiobot.chat.ui.graphics import image_renderable

            graphics = image_renderable() is not None
        renderer = RichDisplay(console, color=color, graphics=graphics)
    return Display(view, renderer, study=options.study, echo_replies=options.oracle)


def _human(
    options: ChatOptions,
    scene: LoadedScene,
    interactive: bool,
    stdin: IO[bytes],
    display: Display,
    conversation: Conversation,
) -> Human:
    from curiobot.chat.ui import humans

    if options.oracle:
        from curiobot.chat.sim.human import SimulatedHuman
        from curiobot.chat.sim.oracle import Oracle, oracle_rng
        from curiobot.chat.sim.readers import DEFAULT_PANEL

        assert scene.truth is not None  # ChatOptions refuses --oracle with --image
        pace = options.pace if options.pace is not None else (ORACLE_PACE if interactive else 0.0)
        # Under the human reading the demo's human reads as a panel of people would.
        panel = DEFAULT_PANEL if options.semantics == "human" else None
        rng = oracle_rng(scene.seed, len(scene.truth.objects), options.strategy)
        oracle = Oracle(scene.truth, rng, panel=panel, features=options.features)
        return SimulatedHuman(oracle, tries=2, delay=pace, notice=display.notice)
    if not interactive:
        return humans.PipedHuman(stdin, notice=display.notice)
    registry = conversation.commands
    completer = humans.ReplyCompleter(
        registry.names(study=options.study),
        known=lambda: sorted(conversation.engine.kb.known_labels()),
        vocabulary=_vocabulary,
        arguments=lambda name: registry.arguments(name, conversation),
    )
    # A study keeps no input history: Up-arrow must not show the previous participant's answers.
    history = None if options.study else humans.history_path()
    return humans.KeyboardHuman(completer, notice=display.notice, history=history)


@cache
def _vocabulary() -> tuple[str, ...]:
    """Labels of every feature the NLU knows, offered by Tab after the known labels.

    The parser's lexicon when it loads, else SPEC's palette and shape names, so
    that completion never depends on the NLU's internals being importable.
    """
    try:
        from curiobot.nlu.lexicon import load_lexicon

        lexicon = load_lexicon()
        words = set(lexicon.colors) | set(lexicon.shapes)
        for labels in lexicon.extra.values():
            words |= labels
    except (ImportError, ValueError, OSError):
        from curiobot.scenes.palette import DEFAULT_COLORS
        from curiobot.scenes.shapes import SHAPES

        words = set(DEFAULT_COLORS) | set(SHAPES)
    return tuple(sorted(words))
