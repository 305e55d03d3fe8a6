"""CLI for seeing and checking results: ``plan --plot DIR --html FILE``, ``experiment``
and ``compare``.  Every command is a thin layer over :mod:`antpath.plot`,
:mod:`antpath.view3d` and :mod:`antpath.experiment`."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import cli
from .io.maps import load_scene
from .progress import Progress
from .validate import validate_path

FORMATS = ("png", "svg", "pdf")


def _formats(text: str) -> tuple[str, ...]:
    fmts = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    bad = [f for f in fmts if f not in FORMATS]
    if not fmts or bad:
        raise argparse.ArgumentTypeError(
            f"formats must be a comma-separated list of {', '.join(FORMATS)}, got {text!r}")
    return fmts


def _planner_list(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected a comma-separated list of planners")
    return names


# ------------------------------------------------------------------ plan --plot / --html
def _plan_options(plan) -> None:
    g = plan.add_argument_group("figures and interactive view")
    g.add_argument("--plot", metavar="DIR",
                   help="write figures (path in 3D, top view, cost per iteration) into DIR")
    g.add_argument("--html", metavar="FILE",
                   help="write an interactive 3D view as one self-contained HTML file")
    g.add_argument("--plot-formats", type=_formats, default=("png", "svg"), metavar="F,...",
                   help="figure formats for --plot (default png,svg)")


def _plan_check_outputs(args, scene):
    """Check ``--plot`` and ``--html`` before any planning time is spent (and before
    ``--export`` is written), like ``--out``."""
    if getattr(args, "plot", None):
        cli.check_output_folder(args.plot)
    if getattr(args, "html", None):
        cli.check_output_path(args.html)
    return scene


def _plan_result(args, result, scene) -> None:
    written = []
    if getattr(args, "plot", None):
        written += plot_result(result, args.plot, formats=args.plot_formats)
    if getattr(args, "html", None):
        from .view3d import scene_figure, write_html
        written.append(write_html(scene_figure(result.problem.grid, [result]), args.html))
    if written and not args.quiet:
        for p in written:
            print(f"wrote {p}")


def plot_result(result, out_dir, *, formats=("png", "svg")) -> list[Path]:
    """The figures of one plan: path in 3D, top view, and cost per iteration (colony)."""
    from .plot import plot_convergence, plot_path_3d, plot_top_view, save_figure
    out = Path(out_dir)
    written = save_figure(plot_path_3d(result), out / "path3d", formats)
    written += save_figure(plot_top_view(result), out / "top_view", formats)
    if result.history.get("iteration_best_cost") is not None:
        written += save_figure(plot_convergence(result), out / "convergence", formats)
    return written


cli.PLAN_OPTION_HOOKS.append(_plan_options)
cli.PLAN_SCENE_HOOKS.append(_plan_check_outputs)
cli.PLAN_RESULT_HOOKS.append(_plan_result)


# ------------------------------------------------------------------ experiment
def _setup_experiment(sub) -> None:
    p = sub.add_parser("experiment", help="run a built-in experiment and write its report")
    which = p.add_subparsers(dest="experiment", parser_class=cli._Parser, metavar="NAME")
    which.required = True
    from .experiment import PAPER_VARIANTS
    e = which.add_parser(
        "paper", help="the paper's study on lab: traditional vs modified colony, both cases")
    e.add_argument("--seeds", type=cli.positive_int, default=30,
                   help="runs per algorithm and case (default 30)")
    e.add_argument("--first-seed", type=cli.nonneg_int, default=0,
                   help="first seed (default 0)")
    e.add_argument("--out", metavar="DIR", default="paper-experiment",
                   help="report folder (default ./paper-experiment)")
    e.add_argument("--ants", type=cli.positive_int, default=31, help="ants m (default 31)")
    e.add_argument("--iterations", type=cli.positive_int, default=50,
                   help="iterations M (default 50)")
    e.add_argument("--variants", type=_planner_list, default=list(PAPER_VARIANTS),
                   metavar="A,B,...",
                   help=f"colony presets, the modified one first "
                        f"(default {','.join(PAPER_VARIANTS)})")
    e.add_argument("--corner", choices=("strict", "loose"), default="strict",
                   help="corner rule (default strict)")
    e.add_argument("--formats", type=_formats, default=("png", "svg"), metavar="F,...",
                   help="figure formats (default png,svg)")
    e.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")


def _run_experiment(args) -> int:
    from .experiment import (
        N_FIGURES,
        check_variants,
        n_runs,
        run_paper_experiment,
        write_report,
    )
    check_variants(args.variants)  # before the progress bar and any run
    cli.check_output_folder(args.out)
    total = n_runs(args.seeds, args.variants)
    with Progress(total, "experiment paper", quiet=args.quiet) as bar:
        exp = run_paper_experiment(seeds=args.seeds, ants=args.ants,
                                   iterations=args.iterations, variants=args.variants,
                                   corner=args.corner, first_seed=args.first_seed,
                                   progress=bar)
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
    return cli.EXIT_OK


cli.register_command("experiment", _setup_experiment, _run_experiment)


# ------------------------------------------------------------------ compare
def _setup_compare(sub) -> None:
    p = sub.add_parser("compare", help="run several planners on one problem: table + figure")
    cli.add_problem_arguments(p)
    p.add_argument("--planners", type=_planner_list,
                   default=["paper", "ant_colony_system", "ant_system", "astar"],
                   metavar="A,B,...",
                   help="planners to run (default paper,ant_colony_system,ant_system,astar)")
    p.add_argument("--seed", type=cli.nonneg_int, default=0, help="random seed (default 0)")
    p.add_argument("--ants", type=cli.positive_int, default=None,
                   help="ants m for the colony planners (default: each preset's)")
    p.add_argument("--iterations", type=cli.positive_int, default=None,
                   help="iterations M for the colony planners (default: each preset's)")
    p.add_argument("--out", metavar="DIR",
                   help="write compare.md, compare.json and the figures into DIR")
    p.add_argument("--formats", type=_formats, default=("png", "svg"), metavar="F,...",
                   help="figure formats (default png,svg)")
    p.add_argument("--html", metavar="FILE", help="write every path into one interactive view")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")


def _run_compare(args) -> int:
    from .exact import AStar
    from .experiment import _EXACT, compare, compare_rows, compare_table, write_compare
    if args.out:
        cli.check_output_folder(args.out)
    if args.html:
        cli.check_output_path(args.html)
    scene = load_scene(args.map)
    problem = cli.build_problem(args, scene)
    params = {k: v for k, v in (("ants", args.ants), ("iterations", args.iterations))
              if v is not None}
    with Progress(len(args.planners), "compare", quiet=args.quiet) as bar:
        results = compare(problem, args.planners, seed=args.seed, params=params,
                          progress=bar, warm_up=cli.warm_up)
    ref = next((r for r in results if r.planner in _EXACT), None)
    checked = list(results)
    if ref is None:
        ref = AStar().solve(problem)
        checked.append(ref)
    # never hand out a path that breaks the rules, whoever produced it (main() exits 3)
    for r in checked:
        if r.solved:
            validate_path(problem, r.path, r.cost)
    optimum = ref.cost if ref.solved else None
    rows = compare_rows(results, optimum)
    if args.out:
        write_compare(results, rows, args.out, optimum=optimum, formats=args.formats)
    if args.html:
        from .view3d import scene_figure, write_html
        write_html(scene_figure(problem.grid, results), args.html)
    if not args.quiet:
        print(compare_table(rows, markdown=False))
        if optimum is not None:
            print(f"exact optimum W* = {optimum:.4f}")
        if args.out:
            print(f"wrote {Path(args.out) / 'compare.md'} and figures")
    return cli.EXIT_OK if all(r.solved for r in results) else cli.EXIT_NO_PATH


cli.register_command("compare", _setup_compare, _run_compare)
