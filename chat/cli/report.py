"""`curiobot report DIR... --out DIR`: one summary, table and set of plots from result folders.

It merges the shards of a batch (`curiobot batch --shard i/n`), or any result
folders of the same settings, and refuses folders whose settings differ
(chat.batch.store.merge_folders). When the shards cover every scene, the
merged results.json is byte-identical to the one a single run writes. With
one folder it re-renders it: other figure formats, another --dpi.

The files are made in a staging folder and moved into --out with results.json
last, as `curiobot batch` does; an --out that holds results is refused
unless --force is given, or it is the one folder being re-rendered.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from curiobot.chat.cli.args import add_figure_options


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "report",
        help="merge batch result folders (shards) into one summary, table and plots",
        description=(
            "Merge the result folders of batches with the same settings (the shards of "
            "one batch, say) into one results.json, summary, table and set of plots."
        ),
    )
    p.add_argument("folders", nargs="+", type=Path, metavar="DIR",
                   help="result folders of curiobot batch")  # fmt: skip
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="where the merged files go")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace the results already in --out")
    p.add_argument("--no-plots", action="store_true",
                   help="skip the figures (and remove those of an earlier report)")  # fmt: skip
    add_figure_options(p)
    p.add_argument("--quiet", action="store_true", help="no table")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from curiobot.chat.batch.plots import ALL_PLOT_FILES
    from curiobot.chat.batch.provenance import provenance_document, read_provenance, start_session
    from curiobot.chat.batch.report import print_report, report_console, write_report_files
    from curiobot.chat.batch.store import (
        PARTIAL_FILE,
        RUNS_FILE,
        STAGING_PREFIX,
        commit_staged,
        held_results,
        lock_folder,
        merge_folders,
        ready_folder,
        remove_outputs,
        remove_stale_staging,
    )
    from curiobot.chat.cli.output import PlainConsole
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import same_file

    session = start_session(getattr(args, "argv", None))
    merged = merge_folders(args.folders)
    out: Path = args.out
    in_place = len(args.folders) == 1 and out.exists() and same_file(out, args.folders[0])
    if not in_place and any(out.exists() and same_file(out, f) for f in args.folders):
        raise UsageError(f"--out {out} is one of the folders being merged; give another")
    if not in_place and not args.force and out.exists() and held_results(out):
        raise UsageError(
            f"{out} already holds results ({', '.join(held_results(out))}); "
            "use --force to replace them"
        )
    ready_folder(out, "output directory")
    lock = lock_folder(out)
    try:
        remove_stale_staging(out)
        sources = [{"folder": str(f.resolve()), "provenance": read_provenance(f)}
                   for f in args.folders]  # fmt: skip
        session.runs = len(merged.runs)
        staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out))
        try:
            from curiobot.chat.batch.provenance import now

            session.ended = now()
            staged = write_report_files(
                staging, merged.runs, merged.strategies, merged.settings,
                plots=not args.no_plots, formats=args.format, dpi=args.dpi,
                provenance=provenance_document(session, sources=sources),
            )  # fmt: skip
            # A merge has no timings or stream of its own: an earlier one's would mislead.
            # Re-rendered in place, the folder keeps its batch's, less the old figures.
            stale = [*ALL_PLOT_FILES]
            if not in_place:
                stale += ["timings.json", PARTIAL_FILE, RUNS_FILE]
            remove_outputs(out, [n for n in stale if n not in {p.name for p in staged}])
            written = commit_staged(staged, out)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        lock.release()
    if not merged.complete:
        print(
            f"curiobot: warning: the folders hold {merged.scenes_present} of the "
            f"{merged.scenes_planned} scenes their settings plan (shards missing)",
            file=sys.stderr,
        )
    if not args.quiet:
        console = report_console() if sys.stdout.isatty() else PlainConsole(sys.stdout)
        print_report(console, merged.runs, merged.strategies)
        from curiobot.chat.sanitize import terminal_safe

        # --out is the user's, but it may hold escape codes like any name (shown, not obeyed).
        print(f"wrote {', '.join(terminal_safe(str(p)) for p in written)}", file=sys.stderr)
    return 0
