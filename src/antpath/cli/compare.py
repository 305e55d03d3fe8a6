"""``antpath compare``: several planners on one problem, a table and figures."""

from __future__ import annotations

from pathlib import Path

from ..mission import compare_on_map
from ..progress import Progress
from ..study.compare import COMPARE_FILES, compare_table, write_compare
from ..viz.style import COMPARE_FIGURES, DEFAULT_FIGURE_FORMATS, figure_files
from .args import (
    add_problem_arguments,
    check_distinct_targets,
    check_folder_apart,
    check_output_folder,
    check_output_path,
    compile_note,
    endpoints,
    figure_formats,
    nonneg_int,
    planner_list,
    positive_int,
)
from .study import add_engine_arguments, executor_from_args

__all__ = ["add_parser", "run"]


def add_parser(sub) -> None:
    """The ``compare`` command."""
    p = sub.add_parser("compare", help="run several planners on one problem: table + figure")
    add_problem_arguments(p)
    p.add_argument("--planners", type=planner_list,
                   default=["paper", "ant_colony_system", "ant_system", "astar"],
                   metavar="A,B,...",
                   help="planners to run (default paper,ant_colony_system,ant_system,astar)")
    p.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default 0)")
    p.add_argument("--ants", type=positive_int, default=None,
                   help="ants m for the colony planners (default: each preset's)")
    p.add_argument("--iterations", type=positive_int, default=None,
                   help="iterations M for the colony planners (default: each preset's)")
    p.add_argument("--out", metavar="DIR",
                   help="write compare.md, compare.json and the figures into DIR")
    p.add_argument("--formats", type=figure_formats, default=DEFAULT_FIGURE_FORMATS,
                   metavar="F,...", help="figure formats (default png,svg)")
    p.add_argument("--html", metavar="FILE", help="write every path into one interactive view")
    add_engine_arguments(p, what="planners", default="this process: the planners run one "
                                                      "after the other, timed alone")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")


def run(args) -> bool:
    """Run ``antpath compare`` (:func:`antpath.mission.compare_on_map`, then the table and
    files); returns whether every planner found a path."""
    executor = executor_from_args(args, in_process=True)  # a bad --scheduler fails first
    check_distinct_targets({"--html": args.html}, {"MAP": args.map})
    if args.out:
        check_output_folder(args.out)
        check_folder_apart("--out", args.out,
                           [*figure_files(COMPARE_FIGURES, args.formats), *COMPARE_FILES],
                           {"--html": args.html})
    if args.html:
        check_output_path(args.html)
    params = {k: v for k, v in (("ants", args.ants), ("iterations", args.iterations))
              if v is not None}
    with Progress(len(args.planners), "compare", quiet=args.quiet) as bar:
        # never hands out a path that breaks the rules, whoever produced it (main() exits 3)
        c = compare_on_map(args.map, endpoints(args), args.planners, corner=args.corner,
                           climb_weight=args.climb_weight, climb=args.climb, seed=args.seed,
                           params=params, progress=bar, executor=executor,
                           on_compile=compile_note(args.quiet))
    if args.out:
        write_compare(c.results, c.rows, args.out, optimum=c.optimum, formats=args.formats)
    if args.html:
        from ..viz.view3d import scene_figure, write_html
        write_html(scene_figure(c.problem.grid, c.results), args.html)
    if not args.quiet:
        print(compare_table(c.rows, markdown=False))
        if c.optimum is not None:
            print(f"exact optimum W* = {c.optimum:.4f}")
        if args.out:
            print(f"wrote {Path(args.out) / 'compare.md'} and figures")
    return c.all_solved
