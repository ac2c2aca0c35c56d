"""The price of clarity: questions under the human reading against the paper reading.

Reads two batch result folders run on the same scenes and strategies, one
with `--semantics paper` and one with `--semantics human`, pairs their runs
by (objects, scene seed, strategy), and prints per strategy and size the mean
questions of each, their ratio, the runs each completed, and the paired
Wilcoxon signed-rank test over the scenes both completed. It also prints the
human reading's describable bound (the edge cover over the objects some clear
question can name) beside the lower bound.

    curiobot batch --scenes 100 --objects 12,20,30 --seed 0 --strategies proposed,cover \\
        --jobs 2 --out out/paper-pc
    curiobot batch --scenes 100 --objects 12,20,30 --seed 0 --strategies proposed,cover \\
        --semantics human --jobs 2 --out out/human
    python bench/clarity.py out/paper-pc out/human

With `--point DIR`, a result folder of the human reading with `--point`, it
then prints the price of describing every object as a markdown table: per
reading, strategy and size, the runs complete, questions / bound over the
complete runs, the questions asked about a marked object per run, and the
describable bound:

    curiobot batch --scenes 100 --objects 12,20,30 --seed 0 --strategies proposed,cover \\
        --semantics human --point --jobs 2 --out out/human-point
    python bench/clarity.py out/paper-pc out/human --point out/human-point
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from scipy.stats import wilcoxon

from curiobot.chat.batch.results import RunResult, load_results


def _by_key(runs: list[RunResult]) -> dict[tuple[int, int, str], RunResult]:
    return {(r.objects, r.scene_seed, r.strategy): r for r in runs}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paper", type=Path, help="a result folder of --semantics paper")
    ap.add_argument("human", type=Path, help="a result folder of --semantics human")
    ap.add_argument(
        "--point", type=Path, default=None, help="a folder of --semantics human --point"
    )
    args = ap.parse_args()
    paper = _by_key(load_results(args.paper / "results.json"))
    human = _by_key(load_results(args.human / "results.json"))
    keys = sorted(set(paper) & set(human))
    groups = sorted({(k[2], k[0]) for k in keys}, key=lambda g: (g[1], g[0]))
    print(
        f"{'strategy':>9} {'N':>3} {'pairs':>5} {'paper q':>8} {'human q':>8} {'ratio':>6} "
        f"{'done p':>6} {'done h':>6} {'LB':>5} {'DLB':>5} {'p (both done)':>14}"
    )
    for strategy, m in groups:
        ks = [k for k in keys if k[0] == m and k[2] == strategy]
        p = [paper[k] for k in ks]
        h = [human[k] for k in ks]
        both = [
            (a.questions, b.questions)
            for a, b in zip(p, h, strict=True)
            if a.complete and b.complete
        ]
        qp = statistics.mean(a for a, _ in both) if both else float("nan")
        qh = statistics.mean(b for _, b in both) if both else float("nan")
        diffs = [b - a for a, b in both]
        pval = wilcoxon(diffs).pvalue if any(diffs) else 1.0
        dlb = [r.describable_bound for r in h if r.describable_bound is not None]
        print(
            f"{strategy:>9} {m:>3} {len(ks):>5} {qp:>8.2f} {qh:>8.2f} {qh / qp:>6.3f} "
            f"{sum(r.complete for r in p):>6} {sum(r.complete for r in h):>6} "
            f"{statistics.mean(r.lower_bound for r in h):>5.2f} "
            f"{statistics.mean(dlb) if dlb else float('nan'):>5.2f} {pval:>14.3g}"
        )

    if args.point is not None:
        readings = (
            ("paper", list(paper.values())),
            ("human", list(human.values())),
            ("human --point", load_results(args.point / "results.json")),
        )
        print()
        print(price_table(readings))


def price_table(readings: tuple[tuple[str, list[RunResult]], ...]) -> str:
    """Markdown: per reading, strategy and size, complete runs, questions / bound over the
    complete runs, pointed questions per run and the mean describable bound."""
    lines = [
        "| reading | strategy | N | runs | done | xLB | pointed | LB | DLB |",
        "|---|---|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for name, runs in readings:
        order = {name: k for k, name in enumerate(dict.fromkeys(r.strategy for r in runs))}
        groups = sorted({(r.objects, r.strategy) for r in runs}, key=lambda g: (g[0], order[g[1]]))
        for m, strategy in groups:
            rs = [r for r in runs if r.objects == m and r.strategy == strategy]
            ratios = [r.ratio for r in rs if r.ratio is not None]
            pointed = [r.pointed for r in rs if r.pointed is not None]
            dlb = [r.describable_bound for r in rs if r.describable_bound is not None]
            done = 100 * sum(r.complete for r in rs) / len(rs)
            lines.append(
                f"| {name} | {strategy} | {m} | {len(rs)} | {done:.0f}% "
                f"| {statistics.mean(ratios):.3f} "
                f"| {f'{statistics.mean(pointed):.2f}' if pointed else '-'} "
                f"| {statistics.mean(r.lower_bound for r in rs):.2f} "
                f"| {statistics.mean(dlb) if dlb else float('nan'):.2f} |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
