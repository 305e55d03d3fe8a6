"""``antpath plan``: one query, from the command line to the JSON record, in one pipeline.

:func:`run` reads top to bottom: check every output target, build the planner, load and
voxelise the map, inflate it for the UAV, make the Problem, solve, validate, smooth,
export, draw, write the record.  Each step is a call into the library; the JSON record is
composed here from the planner's :class:`~antpath.result.Result` (never edited) and what
the pipeline's own steps did (:func:`plan_record`, documented in ``docs/record.md``).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace

from ..colony.presets import preset_names
from ..cost import CostModel
from ..errors import InvalidParameterError
from ..export import (
    EXPORT_SUFFIXES,
    FIRMWARE_TYPES,
    GeoReference,
    export_waypoints,
)
from ..inflate import MEASURES, blocks_no_cell, check_endpoints_clear, inflate
from ..io.atomic import write_text_atomic
from ..io.maps import UNKNOWN_MODES, load_scene
from ..io.movingai import load_scenarios
from ..planners import is_colony, make_planner, planner_names, warm_up
from ..problem import Problem
from ..progress import Progress
from ..result import Result, to_json
from ..smoothing import SMOOTHERS, smooth
from ..validate import validate_path
from ..viz.style import DEFAULT_FIGURE_FORMATS, PLAN_FIGURES
from .args import (
    Given,
    UsageError,
    add_colony_arguments,
    add_problem_arguments,
    any_float,
    check_mission_targets,
    check_modifiers,
    colony_params,
    compiling_note,
    figure_formats,
    nonneg_float,
    nonneg_int,
    note,
    positive_float,
    resolve_endpoints,
)

__all__ = ["BIG_MAP_CELLS", "DEFAULT_PLANNER", "add_map_options", "add_parser",
           "benchmark_line", "plan_record", "run", "scenario_query", "summary"]

#: above this many cells the summary shows x,y,z coordinates instead of the paper's numbers
BIG_MAP_CELLS = 99_999

#: the planner ``plan`` runs without ``--planner``: the paper's modified colony
DEFAULT_PLANNER = "paper"


def add_map_options(p) -> None:
    """``--resolution`` and ``--unknown``, the voxelisation options of :func:`load_scene`."""
    p.add_argument("--resolution", type=positive_float, metavar="M",
                   help="cell size in metres to voxelise an OctoMap (.bt/.ot, default: the "
                        "tree's) or a point cloud (.ply/.pcd/.xyz, default: its antpath grid "
                        "comment, else 0.1)")
    p.add_argument("--unknown", choices=UNKNOWN_MODES, default="free",
                   help="OctoMap space no leaf covers: free (default) or occupied")


def _home(text: str) -> GeoReference:
    try:
        return GeoReference.parse(text)
    except Exception as exc:  # an InvalidParameterError, shown as argparse's one line
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub) -> None:
    """The ``plan`` command and every option it takes."""
    plan = sub.add_parser("plan", help="plan a path on a map")
    add_problem_arguments(plan)
    plan.add_argument("--planner", default=DEFAULT_PLANNER,
                      help=f"planner: {', '.join(planner_names())} (default: "
                           f"{DEFAULT_PLANNER}, the paper's modified ant colony)")
    plan.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default 0)")
    plan.add_argument("--out", metavar="FILE",
                      help="write the result as JSON (- : to stdout, the summary then goes "
                           "to stderr)")
    plan.add_argument("--scen", metavar="FILE.3dscen",
                      help="a Moving AI scenario file: plan its scenario --line N under the "
                           "benchmark's rules (strict corners, climb weight 0) and print the "
                           "listed optimum beside ours")
    plan.add_argument("--line", type=nonneg_int, metavar="N",
                      help="the scenario of --scen to run (0-based, as in study specs)")
    plan.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")

    add_colony_arguments(plan.add_argument_group(
        "ant colony (with --planner aco or a preset name)"), preset_names())

    g = plan.add_argument_group("real maps, UAV size, smoothing and export")
    add_map_options(g)
    g.add_argument("--uav-radius", type=nonneg_float, default=0.0, metavar="R",
                   help="UAV radius in metres: obstacles are inflated by R + margin; with "
                        "the default --clearance-measure centre the clearance is guaranteed "
                        "at cell centres only (a clearance of half a cell or less blocks no "
                        "cell), use --clearance-measure cell for every point of a cell")
    g.add_argument("--margin", type=nonneg_float, default=0.0, metavar="M",
                   help="extra safety margin in metres (default 0)")
    g.add_argument("--clearance-measure", action=Given, choices=MEASURES, default="centre",
                   help="what keeps the clearance: each free cell's centre (default) or "
                        "every point of it (cell)")
    g.add_argument("--smooth", choices=SMOOTHERS, default="none",
                   help="smooth the path: shortcut (any-angle line of sight) or spline "
                        "(curvature-continuous); default none")
    g.add_argument("--export", metavar="FILE",
                   help=f"write the waypoints; format by suffix: {', '.join(EXPORT_SUFFIXES)}")
    g.add_argument("--home", action=Given, type=_home, metavar="LAT,LON,ALT",
                   help="geodetic position of the map origin (degrees, degrees, metres AMSL), "
                        "needed for .plan and .waypoints")
    g.add_argument("--heading", action=Given, type=any_float, default=0.0, metavar="DEG",
                   help="bearing of the map's +x axis, degrees clockwise from north "
                        "(default 0)")
    g.add_argument("--firmware", action=Given, choices=tuple(FIRMWARE_TYPES), default="px4",
                   help="firmwareType written into a .plan (default px4)")

    f = plan.add_argument_group("figures and interactive view")
    f.add_argument("--plot", metavar="DIR",
                   help="write figures (path in 3D, top view, cost per iteration) into DIR")
    f.add_argument("--html", metavar="FILE",
                   help="write an interactive 3D view as one self-contained HTML file")
    f.add_argument("--plot-formats", action=Given, type=figure_formats,
                   default=DEFAULT_FIGURE_FORMATS, metavar="F,...",
                   help="figure formats for --plot (default png,svg)")


#: options that modify another option: flag -> (whether its base is on, what it needs)
def _modifier_rules(args) -> dict:
    clearance = args.uav_radius + args.margin > 0
    return {"--home": (bool(args.export), "--export"),
            "--heading": (bool(args.export), "--export"),
            "--firmware": (bool(args.export), "--export"),
            "--plot-formats": (bool(args.plot), "--plot"),
            "--clearance-measure": (clearance, "--uav-radius (or --margin) above 0")}


def _check_targets(args) -> None:
    """Step 1: every output target can be written, no two name one file, none is the map."""
    check_modifiers(args, _modifier_rules(args))
    inputs = {"MAP": args.map}
    if getattr(args, "scen", None):
        inputs["--scen"] = args.scen
    check_mission_targets(args, inputs, PLAN_FIGURES)


def _check_cost_range(grid, climb_weight: float) -> None:
    """Refuse a climb weight for which a path's cost W = L + k·h could overflow."""
    bound = grid.n_cells * grid.cell_size * 2.0 * (1.0 + climb_weight)
    if not math.isfinite(bound):
        raise InvalidParameterError(f"--climb-weight {climb_weight:g} on this map makes path "
                                    f"costs overflow; choose a smaller weight")


def run(args) -> bool:
    """Run ``antpath plan``; returns whether a path was found."""
    # 1. every output target, before any time is spent on the map or the search
    _check_targets(args)
    # human lines go to stdout, unless stdout carries the JSON record (--out -)
    human = sys.stderr if args.out == "-" else sys.stdout

    # 2. the map, voxelised with the user's options, and the query's ends
    scene = load_scene(args.map, resolution=args.resolution, unknown=args.unknown)
    benchmark = None
    if getattr(args, "scen", None) is not None or getattr(args, "line", None) is not None:
        benchmark = scenario_query(args, scene)
        start, goal = benchmark.start, benchmark.goal
    else:
        start, goal = resolve_endpoints(args, scene)

    # 3. the UAV's size: obstacles grown by its clearance
    grid, inflation = scene.grid, None
    clearance = args.uav_radius + args.margin
    if clearance > 0:
        if blocks_no_cell(grid, clearance, measure=args.clearance_measure):
            note(f"antpath: warning: clearance {clearance:g} m blocks no extra cell at "
                 f"{grid.cell_size:g} m cells with --clearance-measure centre; use "
                 f"--clearance-measure cell for a guarantee at every point")
        grid = inflate(scene.grid, args.uav_radius, margin=args.margin,
                       measure=args.clearance_measure)
        check_endpoints_clear(scene.grid, grid, {"start": start, "goal": goal},
                              radius=args.uav_radius, margin=args.margin,
                              measure=args.clearance_measure)
        inflation = {"uav_radius": args.uav_radius, "margin": args.margin,
                     "clearance": clearance, "measure": args.clearance_measure,
                     "cells_blocked": grid.n_occupied - scene.grid.n_occupied}

    # 4. the query and the planner
    _check_cost_range(grid, args.climb_weight)
    problem = Problem(grid, start, goal, corner=args.corner,
                      cost=CostModel(climb_weight=args.climb_weight, climb=args.climb))
    planner = make_planner(args.planner, **colony_params(
        args, args.planner, is_colony=is_colony(args.planner)))

    # 5. solve (compiling the kernels is not timed), and never hand out a broken path
    warm_up(planner, problem, on_compile=None if args.quiet else compiling_note)
    with Progress(1, f"plan {args.planner}", quiet=args.quiet) as bar:
        result = planner.solve(problem, seed=args.seed, callback=bar.colony_callback())
        bar.advance()
    if result.solved:
        validate_path(problem, result.path, result.cost)
    if not args.quiet or not result.solved:
        print(summary(result), file=human)
        if benchmark is not None:
            print(benchmark_line(result, benchmark), file=human)

    # 6. the flyable path: smoothed, then exported
    smoothing = None
    if result.solved:
        path = smooth(result, args.smooth)
        if args.smooth != "none":
            smoothing = path.to_dict()
            if not args.quiet:
                print(f"smoothed ({args.smooth}): {len(result.path)} cells -> "
                      f"{len(path.waypoints_m)} waypoints, L {path.length_before:.3f} -> "
                      f"{path.length:.3f} m, h {path.climb_before:.3f} -> {path.climb:.3f} m, "
                      f"W {path.cost_before:.4f} -> {path.cost:.4f}", file=human)
        if args.export:
            geo = replace(args.home, heading_deg=args.heading) if args.home else None
            export_waypoints(path, args.export, geo=geo, firmware=args.firmware)
            if not args.quiet:
                print(f"exported {len(path.waypoints_m)} waypoints to {args.export}",
                      file=human)
    elif args.export:
        note(f"antpath: no path, nothing exported to {args.export}")

    # 7. figures and the interactive view
    written = []
    if args.plot:
        from ..viz.plot import save_result_figures
        written += save_result_figures(result, args.plot, formats=args.plot_formats)
    if args.html:
        from ..viz.view3d import scene_figure, write_html
        written.append(write_html(scene_figure(problem.grid, [result]), args.html))

    # 8. the record
    if args.out:
        record = plan_record(result, map_source=args.map, inflation=inflation,
                             smoothing=smoothing)
        if args.out == "-":
            sys.stdout.write(to_json(record).rstrip("\n") + "\n")
        else:
            written.append(write_text_atomic(args.out, to_json(record)))
    if not args.quiet:
        for p in written:
            print(f"wrote {p}", file=human)
    return result.solved


def scenario_query(args, scene):
    """The ``--scen FILE --line N`` query: the N-th (0-based) scenario of a Moving AI
    ``.3dscen`` file, run under the benchmark's rules (strict corners, climb weight 0)."""
    if args.scen is None or args.line is None:
        raise UsageError("--scen and --line go together: --scen FILE.3dscen --line N")
    clash = [f for f in ("--start", "--start-cell", "--goal", "--goal-cell", "--pair")
             if getattr(args, f[2:].replace("-", "_"), None) is not None]
    if clash:
        raise UsageError(f"{clash[0]} cannot be combined with --scen: the scenario gives "
                         f"the start and goal")
    given = getattr(args, "given", None) or set()
    for flag, value, rule in (("--climb-weight", args.climb_weight, 0.0),
                              ("--corner", args.corner, "strict")):
        if flag in given and value != rule:
            raise UsageError(f"{flag} {value} differs from the Moving AI rules "
                             f"(--corner strict, --climb-weight 0) --scen runs under")
    args.climb_weight, args.corner = 0.0, "strict"
    scens = load_scenarios(args.scen)
    if not 0 <= args.line < len(scens):
        raise InvalidParameterError(f"--line {args.line}: {args.scen} has scenarios "
                                    f"0..{len(scens) - 1}")
    return scens[args.line]


def benchmark_line(result: Result, scenario) -> str:
    """The listed optimum beside ours (in cells: Moving AI lists lengths in cells)."""
    if not result.solved:
        return f"  listed optimum {scenario.optimal:.4f}; ours: {result.status}"
    ours = result.cost / result.problem.grid.cell_size
    gap = round(ours / scenario.optimal - 1, 6) + 0.0 if scenario.optimal > 0 else 0.0
    return f"  listed optimum {scenario.optimal:.4f}, ours {ours:.4f} (gap {gap:+.2%})"


def plan_record(result: Result, *, map_source, inflation: dict | None = None,
                smoothing: dict | None = None) -> dict:
    """The JSON record of one ``plan``: the Result's own data, with what the pipeline did
    added under ``stats`` (``map_source``; ``inflation`` and ``smoothing`` when they ran).

    The keys are documented in ``docs/record.md``; outside tools read them.
    """
    record = result.to_dict()
    stats = dict(record["stats"])
    stats["map_source"] = str(map_source)
    if inflation is not None:
        stats["inflation"] = inflation
    if smoothing is not None:
        stats["smoothing"] = smoothing
    record["stats"] = stats
    return record


def summary(result: Result) -> str:
    """The lines ``plan`` prints about a result."""
    p = result.problem
    head = (f"{result.planner}: {result.status} on {p.grid.name or 'map'} "
            f"{p.start} -> {p.goal} ({p.corner} corners, k={p.cost.climb_weight:g})")
    stop = result.stats.get("stop_reason")
    if stop not in (None, "iterations"):
        head += f", stopped by {stop} after {result.stats.get('iterations')} iterations"
    if not result.solved:
        return head
    # the paper's numbers on small maps; on big ones coordinates mean more than 8 digits
    if p.grid.n_cells <= BIG_MAP_CELLS:
        cells, label = [str(c) for c in result.path_cells], "cells"
    else:
        cells, label = ["{},{},{}".format(*c) for c in result.path], "cells x,y,z"
    shown = " ".join(cells) if len(cells) <= 24 else \
        " ".join(cells[:10]) + " ... " + " ".join(cells[-10:])
    return (f"{head}\n  W = {result.cost:.4f}  (L = {result.length:.4f} m, "
            f"h = {result.climb:.4f} m), {len(cells)} cells, {result.elapsed_s:.3f} s, "
            f"seed {result.seed}\n  {label}: {shown}")
