"""`curiobot chat`: teach the robot the names of the things in a scene.

In a terminal it is an interactive chat (prompt_toolkit for input, rich for
output); with stdin or stdout not a terminal it reads one reply per line and
writes one plain line per robot utterance (SPEC section 3). Ctrl-D, /quit and
Ctrl-C at the prompt end the session with exit code 0, knowledge saved with
--kb. A SIGINT or SIGTERM from outside (a piped session, `kill`) ends it the
same way but exits 130 or 143. Exit 1 means the session ran, but something
could not be saved; the last lines say what.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.cli.args import features, options_of, seed
from curiobot.chat.session import DEFAULT_FEATURES, ObserverFactory
from curiobot.scenes.bundled import DEFAULT_SCENE, PAPER_KNOWS

if TYPE_CHECKING:
    from curiobot.chat.safeio import FileUse
    from curiobot.chat.session import ChatOptions


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "chat",
        help="teach the robot a scene, in a conversation",
        description=(
            "The robot looks at a scene of colored shapes and asks you what things are called, "
            "until it knows every label. Answer in your own words; /help lists the commands."
        ),
    )
    source = p.add_argument_group(f"scene (default: the bundled {DEFAULT_SCENE})")
    source.add_argument(
        "--scene", metavar="FILE.json", help="a truth scene file, or a bundled scene name"
    )
    source.add_argument(
        "--image", metavar="FILE.png", help="a picture of flat-colored shapes on white"
    )
    source.add_argument("--objects", type=int, metavar="N", help="a generated scene of N objects")
    source.add_argument("--seed", type=seed, metavar="S", help="the generated scene's seed")
    p.add_argument(
        "--knows",
        default=PAPER_KNOWS,
        metavar="LABELS",
        help=f'labels the robot knows at the start (default "{PAPER_KNOWS}"; "" for none)',
    )
    p.add_argument(
        "--features",
        type=features,
        default=DEFAULT_FEATURES,
        metavar="LIST",
        help="what the robot learns: color,shape (default) or color,shape,size",
    )
    p.add_argument("--strategy", default="proposed", help="question strategy (default proposed)")
    p.add_argument(
        "--semantics",
        choices=("human", "paper"),
        default="human",
        help="how questions describe objects: human (default; only what a person resolves at "
        "a glance) or paper (the paper's neighbour graph and 3 x 3 grid)",
    )
    p.add_argument(
        "--max-level", type=int, default=3, metavar="N", help="highest question level, 1-3"
    )
    p.add_argument(
        "--no-reask", action="store_true", help='do not re-ask about an object after "which one?"'
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help='confirm each label learned with a yes/no question ("Is the color of ... red?"); '
        "two agreeing answers make a label sure, as batch --noise does",
    )
    p.add_argument("--kb", metavar="FILE", help="knowledge file: loaded now, saved after each step")
    p.add_argument("--log", metavar="FILE.jsonl", help="append one JSON line per question asked")
    p.add_argument("--png", metavar="FILE", help="where to write the scene's picture")
    p.add_argument(
        "--point", action="store_true", help="circle the object asked about in the picture (demo)"
    )
    p.add_argument(
        "--no-point",
        action="store_true",
        help='never mark the object in the picture (after a second "which one?", or for an '
        "object no clear question can name)",
    )
    p.add_argument(
        "--no-color",
        action="store_true",
        help="no color: list the scene's objects as text instead of drawing it (as NO_COLOR=1)",
    )
    p.add_argument("--oracle", action="store_true", help="let the simulated human answer (demo)")
    p.add_argument(
        "--pace", type=float, metavar="SECONDS", help="pause between --oracle turns (default 0.8)"
    )
    p.add_argument(
        "--study", action="store_true",
        help="user-study mode: no scores, no input history, session start and end rows in the "
        "log, one log file per session",
    )  # fmt: skip
    study = p.add_argument_group("user study (with --study)")
    study.add_argument("--participant", metavar="ID", help="the participant's ID, for the log")
    study.add_argument("--condition", metavar="NAME", help="the study condition, for the log")
    study.add_argument(
        "--intro", metavar="FILE",
        help="instructions or a consent text, shown and acknowledged before the first question",
    )  # fmt: skip
    study.add_argument(
        "--study-dir", metavar="DIR",
        help="where each session writes its own log, without --log (default study-logs/)",
    )  # fmt: skip
    p.add_argument(
        "--record", metavar="FILE", help="write the session as a transcript that replays green"
    )
    p.set_defaults(run=run)


def extra_observers(args: argparse.Namespace) -> list[ObserverFactory]:
    """Observers that further options add to a session (e.g. a transcript recorder's --record).

    Each is a factory called with the built session's context; the display,
    knowledge saver and event log are always there and come first.
    """
    factories: list[ObserverFactory] = []
    if args.record:
        from curiobot.chat.persistence import check_writable_target
        from curiobot.chat.replay import check_record_target, recorder_factory

        path = Path(args.record).expanduser()
        check_writable_target(path, "transcript file")
        check_record_target(path, None if args.kb is None else Path(args.kb).expanduser())
        factories.append(recorder_factory(path))
    return factories


def extra_outputs(args: argparse.Namespace) -> list[FileUse]:
    """Files the extra observers write, checked against the session's own files."""
    from curiobot.chat.safeio import FileUse

    uses: list[FileUse] = []
    if args.record:
        from curiobot.chat.replay import kb_copy_path

        path = Path(args.record).expanduser()
        uses.append(FileUse("--record", path, written=True))
        if args.kb:
            uses.append(FileUse("--record (knowledge copy)", kb_copy_path(path), written=True))
    return uses


def options_from(args: argparse.Namespace) -> ChatOptions:
    """The session's options from the command line (paths expanded, --no-reask turned)."""
    from curiobot.chat.session import ChatOptions

    def path(value: str | None) -> Path | None:
        return None if value is None else Path(value).expanduser()

    names = ("image", "kb", "log", "png", "intro", "study_dir")
    paths = {name: path(getattr(args, name)) for name in names}
    return options_of(
        ChatOptions,
        args,
        **paths,
        reask=not args.no_reask,
        pointing=not args.no_point,
        color=not args.no_color,
    )


def run(args: argparse.Namespace) -> int:
    from curiobot.chat import interrupts
    from curiobot.chat.sanitize import one_line
    from curiobot.chat.session import build_session

    options = options_from(args)
    # SIGTERM ends the session like Ctrl-C: cleanly, knowledge saved, then exit 143.
    interrupts.handle_sigterm()
    interactive = sys.stdin.isatty() and sys.stdout.isatty()
    session = build_session(
        options,
        stdin=sys.stdin.buffer,
        stdout=sys.stdout,
        interactive=interactive,
        extra_observers=extra_observers(args),
        outputs=extra_outputs(args),
    )
    try:
        session.run()  # an interrupt is raised on (exit 130 or 143), after the session is wound up
    finally:
        if session.lost:
            print(f"curiobot: error: {one_line(' '.join(session.lost))}", file=sys.stderr)
    return 1 if session.lost else 0
