"""``antpath tour``: one flight through many waypoints, or a TSPLIB instance, in one pipeline.

On a map :func:`run` turns the arguments into the mission options shared with ``plan`` and
makes one library call, :func:`antpath.mission.fly_tour` (output targets, the map, the
waypoints, the UAV's clearance, the tour, smoothing leg by leg), then prints; the
library's writers write the export, the figures and the record.  On a ``.tsp``/``.atsp``
file it orders the instance's cities (:func:`antpath.mission.order_tsplib`) and records
``order`` and TSPLIB's integer ``length``.  The record's keys are listed in
``docs/tour.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..cost import CLIMB_MODES
from ..errors import InvalidParameterError
from ..export import EXPORT_SUFFIXES, FIRMWARE_TYPES
from ..inflate import MEASURES
from ..mission import export_mission, fly_tour, order_tsplib, write_figures, write_record
from ..mission.tour import cap_workers, read_waypoints
from ..problem import CORNER_RULES
from ..progress import Progress
from ..smoothing import SMOOTHERS
from ..tour import TOUR_PRESETS
from ..tour.legs import STRATEGIES
from ..tour.order import METHODS
from ..viz.style import DEFAULT_FIGURE_FORMATS
from .args import (
    Given,
    any_float,
    check_distinct_targets,
    check_output_path,
    compile_note,
    figure_formats,
    home,
    mission_options,
    nonneg_float,
    nonneg_int,
    positive_float,
    triple,
    warning,
)
from .plan import add_map_options

__all__ = ["TSPLIB_SUFFIXES", "add_parser", "read_waypoints", "run"]

TSPLIB_SUFFIXES = (".tsp", ".atsp")


def add_parser(sub) -> None:
    """The ``tour`` command and every option it takes."""
    p = sub.add_parser("tour", help="plan one flight through many waypoints (or solve a "
                                    "TSPLIB .tsp file)")
    p.add_argument("map", help="map file or built-in scene name, or a TSPLIB .tsp/.atsp file")
    p.add_argument("--waypoints", metavar="W.csv",
                   help="waypoints, one x,y,z per line (0-based cells; a header is allowed)")
    p.add_argument("--waypoint", type=triple, action="append", default=[], metavar="X,Y,Z",
                   help="a waypoint (repeatable; added after those of --waypoints)")
    p.add_argument("--start", type=triple, metavar="X,Y,Z",
                   help="start (and, unless --open, end) of the flight; default a waypoint")
    p.add_argument("--open", action="store_true", help="do not fly back to the start")
    p.add_argument("--corner", action=Given, choices=CORNER_RULES, default="strict",
                   help="corner rule (default strict)")
    p.add_argument("--climb-weight", action=Given, type=nonneg_float, default=1.0,
                   metavar="K",
                   help="climb weight k in W = L + k*h (default 1; > 0 makes legs asymmetric)")
    p.add_argument("--climb", action=Given, choices=CLIMB_MODES, default="ascent",
                   help="climb height h: total ascent (default) or total |dz|")
    p.add_argument("--seed", type=nonneg_int, default=0, help="random seed (default 0)")
    p.add_argument("--time-limit", type=positive_float, metavar="T",
                   help="seconds the tour may take: the leg searches, then the ordering "
                        "colony with what is left (default: no limit; the colony stops "
                        "when it stagnates)")
    p.add_argument("--legs", choices=STRATEGIES, default="auto",
                   help="how the exact legs are searched: auto (default: chosen from the "
                        "map and the waypoint count), dijkstra (one search per waypoint), "
                        "astar (one per pair) or candidates (each waypoint's nearest, the "
                        "rest when a tour uses them)")
    p.add_argument("--method", choices=METHODS, default="auto",
                   help="ordering: auto (Held-Karp for small tours, else the colony), exact "
                        "or colony")
    p.add_argument("--preset", choices=tuple(TOUR_PRESETS), default="mmas",
                   help="ordering colony: mmas (MAX-MIN, default) or acs")
    p.add_argument("--workers", type=nonneg_int, default=0, metavar="N",
                   help="threads for legs and ants (default 0: every core)")
    p.add_argument("--out", metavar="FILE",
                   help="write the tour as JSON ('-': to stdout, the summary to stderr)")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    g = p.add_argument_group("real maps, UAV size, smoothing and export")
    add_map_options(g)
    g.add_argument("--uav-radius", action=Given, type=nonneg_float, default=0.0,
                   metavar="R",
                   help="UAV radius in metres: obstacles are inflated by R + margin")
    g.add_argument("--margin", action=Given, type=nonneg_float, default=0.0, metavar="M",
                   help="extra safety margin in metres (default 0)")
    g.add_argument("--clearance-measure", action=Given, choices=MEASURES, default="centre",
                   help="what keeps the clearance: cell centres (default) or every point")
    g.add_argument("--smooth", action=Given, choices=SMOOTHERS, default="none",
                   help="smooth each leg: shortcut or spline (default none)")
    g.add_argument("--export", metavar="FILE",
                   help=f"write the flight's waypoints: {', '.join(EXPORT_SUFFIXES)}")
    g.add_argument("--home", action=Given, type=home, metavar="LAT,LON,ALT",
                   help="geodetic position of the map origin, needed for .plan/.waypoints")
    g.add_argument("--heading", action=Given, type=any_float, default=0.0, metavar="DEG",
                   help="bearing of the map's +x axis, degrees clockwise from north")
    g.add_argument("--firmware", action=Given, choices=tuple(FIRMWARE_TYPES), default="px4",
                   help="firmwareType written into a .plan (default px4)")
    f = p.add_argument_group("figures and interactive view")
    f.add_argument("--plot", metavar="DIR", help="write the tour's figures into DIR")
    f.add_argument("--html", metavar="FILE",
                   help="write an interactive 3D view with the visiting order")
    f.add_argument("--plot-formats", action=Given, type=figure_formats,
                   default=DEFAULT_FIGURE_FORMATS, metavar="F,...",
                   help="figure formats for --plot (default png,svg)")


def run(args) -> bool:
    """Run ``antpath tour`` (:func:`antpath.mission.fly_tour`, or
    :func:`antpath.mission.order_tsplib` on a TSPLIB file, then its lines and files);
    returns True (bad input raises)."""
    workers = cap_workers(args.workers, on_warning=warning)
    if Path(str(args.map)).suffix.lower() in TSPLIB_SUFFIXES:
        return _run_tsplib(args, workers)
    quiet, options = args.quiet, mission_options(args)
    mission = fly_tour(args.map, options, waypoints=args.waypoint,
                       waypoints_file=args.waypoints, start=args.start,
                       closed=not args.open, seed=args.seed, time_limit=args.time_limit,
                       method=args.method, legs=args.legs, preset=args.preset,
                       workers=workers, on_warning=warning, show_progress=not quiet,
                       on_compile=compile_note(quiet))
    human = _human(args)
    if not quiet:
        print(summary(mission.tour, mission.flight.problem.grid), file=human)
    if options.export:
        export_mission(mission)
        if not quiet:
            print(f"exported {len(mission.flyable.waypoints_m)} waypoints to "
                  f"{options.export}", file=human)
    with Progress(0, "figures", quiet=quiet or not options.plot, unit="file") as bar:
        written = write_figures(mission, progress=bar.update_to)
    if not quiet:
        for p in written:
            print(f"wrote {p}", file=human)
    if args.out:
        write_record(mission.record(), args.out)
    return True


def _human(args):
    """Where the human lines go: stdout, unless stdout carries the JSON record
    (``--out -``)."""
    return sys.stderr if args.out == "-" else sys.stdout


def summary(tour, grid) -> str:
    """The lines ``tour`` prints."""
    f = tour.flight
    s = f.stats
    return (f"tour: {f.status} on {grid.name or 'map'}, {len(tour.waypoints)} waypoints, "
            f"{'closed' if tour.closed else 'open'}, order by {f.params['method']}\n"
            f"  W = {f.cost:.4f}  (L = {f.length:.4f} m, h = {f.climb:.4f} m), "
            f"{len(f.path)} cells, {f.elapsed_s:.3f} s (legs {s['legs_s']:.3f} s, "
            f"order {s['order_s']:.3f} s), seed {f.seed}\n"
            f"  legs: {_legs_line(s)}\n"
            f"  order: {' '.join(map(str, tour.order))}")


def _legs_line(stats) -> str:
    """Which leg strategy ran, its searches, and the legs the order saw as lower bounds."""
    legs = stats.get("legs", {})
    how = legs.get("strategy", "?")
    if legs.get("requested") == "auto":
        how += " (auto)"
    line = f"{how}, {legs.get('searches', 0)} searches"
    if legs.get("lower_bound_legs"):
        rounds = legs.get("lazy_rounds", 1)
        line += (f"; {legs['lower_bound_legs']} legs never flown kept as lower bounds, "
                 f"ordered {'once' if rounds == 1 else f'{rounds} times'}")
    return line


def _run_tsplib(args, workers: int) -> bool:
    check_distinct_targets({"--out": args.out}, {"MAP": args.map})
    if args.out and args.out != "-":
        check_output_path(args.out)
    given = [f for f, v in (("--waypoints", args.waypoints), ("--waypoint", args.waypoint),
                            ("--start", args.start), ("--export", args.export),
                            ("--plot", args.plot), ("--html", args.html),
                            ("--resolution", args.resolution)) if v]
    given += sorted(getattr(args, "given", None) or ())
    if args.unknown != "free":
        given.append("--unknown")
    if given:
        raise InvalidParameterError(f"antpath tour: {', '.join(given)} apply to maps, not "
                                    f"to a TSPLIB file")
    record, line = order_tsplib(args.map, closed=not args.open, seed=args.seed,
                                method=args.method, preset=args.preset, workers=workers,
                                time_limit=args.time_limit,
                                on_compile=compile_note(args.quiet))
    if not args.quiet:
        print(line, file=_human(args))
    if args.out:
        write_record(record, args.out)
    return True
