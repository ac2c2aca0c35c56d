"""`curiobot study export|report DIR`: a user study's logs as CSV files, and compared by condition.

DIR is a study folder: the logs of `curiobot chat --study` sessions (one
file per session by default, see chat.study.session). `export` writes one
CSV row per question and one per session (chat.study.export); `report`
prints per-condition means with bootstrap intervals and the tests between
conditions, and writes them with a figure (chat.study.report). Bad input
(no such folder, no sessions, a corrupt line) is one line and exit 2; a torn
last line of a log is skipped with a warning.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from curiobot.chat.cli.args import add_figure_options

#: Where `study report` writes without --out: a folder inside the study folder.
DEFAULT_REPORT_DIR = "report"


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "study",
        help="export and compare the logs of a user study (chat --study)",
        description="Read a folder of `curiobot chat --study` logs: export them as CSV, or "
        "compare the conditions.",
    )
    actions = p.add_subparsers(dest="study_command", metavar="ACTION", required=True,
                               parser_class=type(p))  # fmt: skip
    export = actions.add_parser(
        "export", help="one CSV row per question, and a second CSV with one row per session",
        description="Write FILE.csv (one row per question) and FILE-sessions.csv (one row per "
        "session: questions, failures, knowledge, time, latency median/mean/max).",
    )  # fmt: skip
    export.add_argument("folder", type=Path, metavar="DIR", help="the study folder of logs")
    export.add_argument(
        "--out", type=Path, required=True, metavar="FILE.csv",
        help="the per-question CSV; the sessions go to FILE-sessions.csv",
    )  # fmt: skip
    export.set_defaults(run=run_export)
    report = actions.add_parser(
        "report", help="compare the conditions: means, intervals, tests and a figure",
        description="Per-condition means with bootstrap 95%% intervals, and two-sided tests "
        "between conditions (Wilcoxon signed-rank when paired, Mann-Whitney U otherwise, "
        "Holm-corrected), printed and written with a figure.",
    )  # fmt: skip
    report.add_argument("folder", type=Path, metavar="DIR", help="the study folder of logs")
    report.add_argument(
        "--out", type=Path, default=None, metavar="DIR",
        help=f"where report.md and the figure go (default DIR/{DEFAULT_REPORT_DIR})",
    )  # fmt: skip
    report.add_argument("--no-plots", action="store_true", help="no figure")
    add_figure_options(report)
    report.add_argument("--quiet", action="store_true", help="print nothing but warnings")
    report.set_defaults(run=run_report)


def _warn(message: str) -> None:
    from curiobot.chat.sanitize import one_line

    print(f"curiobot: warning: {one_line(message)}", file=sys.stderr)


def _check_out(path: Path, folder: Path, what: str) -> None:
    from curiobot.chat.errors import UsageError

    if path.suffix == ".jsonl" and path.parent.resolve() == folder.resolve():
        raise UsageError(f"{what} {path} is in the study folder and would be read as a log")


def run_export(args: argparse.Namespace) -> int:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import check_output_path, make_parent, reason
    from curiobot.chat.study.export import sessions_path, write_export
    from curiobot.chat.study.sessions import read_study

    out: Path = args.out
    check_output_path(out, "--out", make_parents=True)
    check_output_path(sessions_path(out), "--out (sessions)", make_parents=True)
    _check_out(out, args.folder, "--out")
    study = read_study(args.folder, warn=_warn)
    make_parent(out, "--out")
    try:
        questions, sessions = write_export(study, out)
    except OSError as exc:
        raise UsageError(f"cannot write {out}: {reason(exc)}") from None
    from curiobot.chat.sanitize import terminal_safe

    rows = sum(len(s.questions) for s in study.sessions)
    print(f"{rows} questions -> {terminal_safe(str(questions))}")
    print(f"{len(study.sessions)} sessions -> {terminal_safe(str(sessions))}")
    return 0


def run_report(args: argparse.Namespace) -> int:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import probe_directory, reason
    from curiobot.chat.study.report import build_report, write_report
    from curiobot.chat.study.sessions import read_study

    study = read_study(args.folder, warn=_warn)
    out: Path = args.out if args.out is not None else args.folder / DEFAULT_REPORT_DIR
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot make --out {out}: {reason(exc)}") from None
    probe_directory(out, "--out")
    summaries, _, text = build_report(study)
    try:
        written = write_report(study, out, summaries, text, formats=args.format, dpi=args.dpi,
                               plots=not args.no_plots)  # fmt: skip
    except OSError as exc:
        raise UsageError(f"cannot write in {out}: {reason(exc)}") from None
    if not args.quiet:
        from curiobot.chat.sanitize import terminal_safe

        for line in text.splitlines():
            print(terminal_safe(line))
        print()
        for path in written:
            print(f"Wrote {terminal_safe(str(path))}")
    return 0
