"""``antpath experiment paper``: the paper's study on ``lab``, measured, with its report."""

from __future__ import annotations

from pathlib import Path

from ..progress import Progress
from ..study.paper import PAPER_VARIANTS, check_variants, n_runs, run_paper_experiment
from ..study.report import N_FIGURES, write_report
from ..viz.style import DEFAULT_FIGURE_FORMATS
from .args import (
    Parser,
    check_output_folder,
    figure_formats,
    nonneg_int,
    planner_list,
    positive_int,
)
from .study import add_engine_arguments, executor_from_args

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    """The ``experiment`` command and its one experiment, ``paper``."""
    p = sub.add_parser("experiment", help="run a built-in experiment and write its report")
    which = p.add_subparsers(dest="experiment", parser_class=Parser, metavar="NAME")
    which.required = True
    e = which.add_parser(
        "paper", help="the paper's study on lab: traditional vs modified colony, both cases")
    e.add_argument("--seeds", type=positive_int, default=30,
                   help="runs per algorithm and case (default 30)")
    e.add_argument("--first-seed", type=nonneg_int, default=0, help="first seed (default 0)")
    e.add_argument("--out", metavar="DIR", default="paper-experiment",
                   help="report folder (default ./paper-experiment)")
    e.add_argument("--ants", type=positive_int, default=31, help="ants m (default 31)")
    e.add_argument("--iterations", type=positive_int, default=50,
                   help="iterations M (default 50)")
    e.add_argument("--variants", type=planner_list, default=list(PAPER_VARIANTS),
                   metavar="A,B,...",
                   help=f"colony presets, the modified one first "
                        f"(default {','.join(PAPER_VARIANTS)})")
    e.add_argument("--corner", choices=("strict", "loose"), default="strict",
                   help="corner rule (default strict)")
    e.add_argument("--formats", type=figure_formats, default=DEFAULT_FIGURE_FORMATS,
                   metavar="F,...", help="figure formats (default png,svg)")
    add_engine_arguments(e, what="runs")
    e.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")


def run(args) -> bool:
    """Run the experiment and write its report; returns True (it has no 'no path')."""
    check_variants(args.variants)  # before the progress bar and any run
    executor = executor_from_args(args)
    check_output_folder(args.out)
    total = n_runs(args.seeds, args.variants)
    with Progress(total, "experiment paper", quiet=args.quiet) as bar:
        exp = run_paper_experiment(seeds=args.seeds, ants=args.ants,
                                   iterations=args.iterations, variants=args.variants,
                                   corner=args.corner, first_seed=args.first_seed,
                                   progress=bar, executor=executor)
    with Progress(N_FIGURES, "figures", quiet=args.quiet) as bar:
        write_report(exp, args.out, formats=args.formats, progress=bar)
    if not args.quiet:
        out = Path(args.out)
        n_figs, n_fmts = len(exp.data["figures"]), len(args.formats)
        print(f"wrote {out / 'report.md'}, {out / 'results.json'} and {n_figs} figures × "
              f"{n_fmts} format{'s' if n_fmts != 1 else ''} ({', '.join(args.formats)}) = "
              f"{n_figs * n_fmts} figure files ({total} colony runs)")
        for c in exp.data["claims"]:
            print(f"  {c['key']}: {c['verdict']}")
    return True
