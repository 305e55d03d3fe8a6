"""``antpath plan``: one query, from the command line to the JSON record.

:func:`run` turns the arguments into mission options at once (the Namespace goes no
further), makes one library call -- :func:`antpath.mission.plan_mission`: the output
targets checked, the map, the UAV's clearance, the query, the planner, validation,
smoothing -- and prints; the library's writers write the export, the figures and the
record (:class:`antpath.mission.Mission`, its keys in ``docs/record.md``).
"""

from __future__ import annotations

import sys

from ..colony.presets import preset_names
from ..export import EXPORT_SUFFIXES, FIRMWARE_TYPES
from ..inflate import MEASURES
from ..io.maps import UNKNOWN_MODES
from ..mission import (
    DEFAULT_PLANNER,
    export_mission,
    plan_mission,
    write_figures,
    write_record,
)
from ..planners import planner_names
from ..result import Result, gap_to_optimum
from ..smoothing import SMOOTHERS
from ..viz.style import DEFAULT_FIGURE_FORMATS
from .args import (
    Given,
    add_colony_arguments,
    add_problem_arguments,
    any_float,
    colony_given,
    compile_note,
    endpoints,
    figure_formats,
    home,
    mission_options,
    nonneg_float,
    nonneg_int,
    note,
    positive_float,
    warning,
)

__all__ = ["BIG_MAP_CELLS", "DEFAULT_PLANNER", "add_map_options", "add_parser",
           "benchmark_line", "run", "smoothing_line", "summary"]

#: above this many cells the summary shows x,y,z coordinates instead of the paper's numbers
BIG_MAP_CELLS = 99_999


def add_map_options(p) -> None:
    """``--resolution`` and ``--unknown``, the voxelisation options of :func:`load_scene`."""
    p.add_argument("--resolution", type=positive_float, metavar="M",
                   help="cell size in metres to voxelise an OctoMap (.bt/.ot, default: the "
                        "tree's) or a point cloud (.ply/.pcd/.xyz, default: its antpath grid "
                        "comment, else 0.1)")
    p.add_argument("--unknown", choices=UNKNOWN_MODES, default="free",
                   help="OctoMap space no leaf covers: free (default) or occupied")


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
    g.add_argument("--home", action=Given, type=home, metavar="LAT,LON,ALT",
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


def run(args) -> bool:
    """Run ``antpath plan``: the mission (:func:`antpath.mission.plan_mission`), then its
    lines and files; returns whether a path was found."""
    quiet, options = args.quiet, mission_options(args)
    # human lines go to stdout, unless stdout carries the JSON record (--out -)
    human = sys.stderr if args.out == "-" else sys.stdout
    mission = plan_mission(args.map, endpoints(args), options, planner=args.planner,
                           colony=colony_given(args), preset=args.preset, seed=args.seed,
                           on_compile=compile_note(quiet),
                           on_warning=warning, show_progress=not quiet)
    result, flyable = mission.flight, mission.flyable
    if not quiet or not result.solved:
        print(summary(result), file=human)
        if mission.scenario is not None:
            print(benchmark_line(result, mission.scenario), file=human)
    if flyable is not None and options.smooth != "none" and not quiet:
        print(smoothing_line(result, flyable), file=human)
    if options.export and flyable is not None:
        export_mission(mission)
        if not quiet:
            print(f"exported {len(flyable.waypoints_m)} waypoints to {options.export}",
                  file=human)
    elif options.export:
        note(f"antpath: no path, nothing exported to {options.export}")
    written = write_figures(mission)
    if args.out:
        written.append(write_record(mission.record(), args.out))
    if not quiet:
        for p in written:
            if p is not None:
                print(f"wrote {p}", file=human)
    return result.solved


def smoothing_line(result: Result, path) -> str:
    """What smoothing did, in one line."""
    return (f"smoothed ({path.method}): {len(result.path)} cells -> "
            f"{len(path.waypoints_m)} waypoints, L {path.length_before:.3f} -> "
            f"{path.length:.3f} m, h {path.climb_before:.3f} -> {path.climb:.3f} m, "
            f"W {path.cost_before:.4f} -> {path.cost:.4f}")


def benchmark_line(result: Result, scenario) -> str:
    """The listed optimum beside ours (in cells: Moving AI lists lengths in cells)."""
    if not result.solved:
        return f"  listed optimum {scenario.optimal:.4f}; ours: {result.status}"
    ours = result.cost / result.problem.grid.cell_size
    gap = round(gap_to_optimum(ours, scenario.optimal), 6) + 0.0
    return f"  listed optimum {scenario.optimal:.4f}, ours {ours:.4f} (gap {gap:+.2%})"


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
