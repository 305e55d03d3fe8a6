"""``antpath tour``: one flight through many waypoints, or a TSPLIB instance, in one pipeline.

On a map :func:`run` reads top to bottom: check every output target, load the map, read
the waypoints, inflate for the UAV, plan the tour (:func:`antpath.tour.plan_tour`: exact
legs, the order, validated flight), smooth leg by leg, export, draw, write the record.
On a ``.tsp``/``.atsp`` file it orders the instance's cities
(:func:`antpath.tour.solve_order`) and records ``order`` and TSPLIB's integer ``length``.
The record's keys are listed in ``docs/tour.md``.
"""

from __future__ import annotations

import re
import sys
from dataclasses import replace
from pathlib import Path

from ..cores import usable_cores
from ..cost import CLIMB_MODES, CostModel
from ..errors import InvalidParameterError
from ..export import EXPORT_SUFFIXES, FIRMWARE_TYPES, export_waypoints
from ..inflate import MEASURES, blocks_no_cell, check_endpoints_clear, inflate
from ..io.atomic import write_text_atomic
from ..io.maps import load_scene
from ..io.text import read_text_limited
from ..io.tsplib import read_tsplib, tour_length
from ..problem import CORNER_RULES
from ..progress import Progress
from ..result import to_json
from ..smoothing import SMOOTHERS
from ..tour import TOUR_PRESETS, plan_tour, solve_order
from ..tour.api import smooth_tour
from ..tour.legs import STRATEGIES
from ..tour.order import METHODS, check_order_size, max_order_nodes
from ..viz.style import DEFAULT_FIGURE_FORMATS, TOUR_FIGURES
from .args import (
    Given,
    any_float,
    check_distinct_targets,
    check_mission_targets,
    check_modifiers,
    check_output_path,
    figure_formats,
    nonneg_float,
    nonneg_int,
    note,
    positive_float,
    triple,
)
from .plan import _home, _modifier_rules, add_map_options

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
    g.add_argument("--home", action=Given, type=_home, metavar="LAT,LON,ALT",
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


#: the largest waypoint file read (10,000 waypoints take about 150 KB)
MAX_WAYPOINT_BYTES = 16 << 20
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_ .()/-]*")


def _is_name(token: str) -> bool:
    """A header field: a name (``x``, ``y_cell``), never a number (``nan``, ``1e3``)."""
    try:
        float(token)
    except ValueError:
        return bool(_NAME.fullmatch(token))
    return False


def read_waypoints(path) -> list[tuple[int, int, int]]:
    """``x,y,z`` per line, whole numbers (``;`` also separates; ``#`` starts a comment;
    blank lines skipped).  The first row is a header only when every field is a name
    (``x,y,z``); every other row is a waypoint or an error naming its line.  At most
    :data:`MAX_WAYPOINT_BYTES`; a FIFO or ``<(…)`` is read like a file."""
    p = Path(path)
    lines = read_text_limited(p, limit=MAX_WAYPOINT_BYTES, what="a waypoint file") \
        .splitlines()
    out: list[tuple[int, int, int]] = []
    first = True
    for i, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        parts = [t.strip() for t in text.replace(";", ",").split(",")]
        if first and all(_is_name(t) for t in parts):
            first = False
            continue  # the header
        first = False
        if len(parts) != 3 or not all(_INTEGER.fullmatch(t) for t in parts):
            shown = line.strip()
            shown = shown if len(shown) <= 60 else shown[:57] + "..."
            raise InvalidParameterError(f"{p}, line {i}: expected x,y,z as three whole "
                                        f"numbers, got {shown!r}")
        out.append(tuple(int(t) for t in parts))
    return out


def _cap_workers(args) -> None:
    """``--workers`` beyond this machine's cores is capped (with a warning): more threads
    than cores only wait for each other."""
    cores = usable_cores()
    if args.workers > cores:
        note(f"antpath: warning: --workers {args.workers} is more than this machine's "
             f"{cores} cores; using {cores}")
        args.workers = cores


def _check_outputs(args) -> None:
    """Options that modify another need it; every output target can be written, no two
    name one file, none is an input."""
    check_modifiers(args, _modifier_rules(args))
    check_mission_targets(args, {"MAP": args.map, "--waypoints": args.waypoints},
                          TOUR_FIGURES)


def run(args) -> bool:
    """Run ``antpath tour``; returns True (bad input raises)."""
    _cap_workers(args)
    if Path(str(args.map)).suffix.lower() in TSPLIB_SUFFIXES:
        return _run_tsplib(args)
    # 1. every output target, before any time is spent
    _check_outputs(args)
    # 2. the map and the waypoints
    scene = load_scene(args.map, resolution=args.resolution, unknown=args.unknown)
    waypoints = (read_waypoints(args.waypoints) if args.waypoints else []) + args.waypoint
    if not waypoints:
        raise InvalidParameterError("antpath tour: no waypoints: give --waypoints W.csv or "
                                    "--waypoint X,Y,Z")
    # 3. the UAV's size
    grid, inflation = scene.grid, None
    if args.uav_radius + args.margin > 0:
        clearance = args.uav_radius + args.margin
        if blocks_no_cell(grid, clearance, measure=args.clearance_measure):
            note(f"antpath: warning: clearance {clearance:g} m blocks no extra cell at "
                 f"{grid.cell_size:g} m cells with --clearance-measure centre; use "
                 f"--clearance-measure cell for a guarantee at every point")
        grid = inflate(scene.grid, args.uav_radius, margin=args.margin,
                       measure=args.clearance_measure)
        ends = {f"waypoint {i}": c for i, c in enumerate(waypoints)}
        if args.start is not None:
            ends = {"start": args.start, **ends}
        check_endpoints_clear(scene.grid, grid, ends, radius=args.uav_radius,
                              margin=args.margin, measure=args.clearance_measure)
        inflation = {"uav_radius": args.uav_radius, "margin": args.margin,
                     "clearance": args.uav_radius + args.margin,
                     "measure": args.clearance_measure,
                     "cells_blocked": grid.n_occupied - scene.grid.n_occupied}
    # 4. the tour: exact legs, the order, the validated flight
    colony = TOUR_PRESETS[args.preset]
    if args.workers:
        colony = replace(colony, workers=args.workers)
    with Progress(0, "legs", quiet=args.quiet, unit="search") as bar:
        tour = plan_tour(grid, waypoints, start=args.start, closed=not args.open,
                         cost=CostModel(climb_weight=args.climb_weight, climb=args.climb),
                         corner=args.corner, seed=args.seed, time_limit=args.time_limit,
                         method=args.method, colony=colony, workers=args.workers or None,
                         legs=args.legs, progress=bar.update_to)
    human = _human(args)
    if not args.quiet:
        print(summary(tour, grid), file=human)
    # 5. smoothing leg by leg, export
    points, smoothing = None, None
    if args.smooth != "none" or args.export:
        points, smoothing = smooth_tour(tour, args.smooth)
    if args.export:
        geo = replace(args.home, heading_deg=args.heading) if args.home else None
        export_waypoints(points, args.export, geo=geo, firmware=args.firmware)
        if not args.quiet:
            print(f"exported {len(points)} waypoints to {args.export}", file=human)
    # 6. figures
    written = []
    labels = _stop_labels(tour)
    if args.plot:
        from ..viz.tour_plots import save_tour_figures
        with Progress(0, "figures", quiet=args.quiet, unit="file") as bar:
            written += save_tour_figures(tour.as_result(), tour.stops, labels, args.plot,
                                         formats=args.plot_formats, progress=bar.update_to)
    if args.html:
        from ..viz.view3d import scene_figure, write_html
        fig = scene_figure(grid, [tour.as_result()], labels=["tour"], stops=tour.stops,
                           stop_labels=labels)
        written.append(write_html(fig, args.html))
    if not args.quiet:
        for p in written:
            print(f"wrote {p}", file=human)
    # 7. the record
    if args.out:
        record = tour.to_dict()
        stats = dict(record["stats"])
        stats["map_source"] = str(args.map)
        if inflation is not None:
            stats["inflation"] = inflation
        if smoothing is not None and args.smooth != "none":
            stats["smoothing"] = {**smoothing, "waypoints_m": points.tolist()}
        record["stats"] = stats
        _write_record(args.out, record)
    return True


def _human(args):
    """Where the human lines go: stdout, unless stdout carries the JSON record
    (``--out -``)."""
    return sys.stderr if args.out == "-" else sys.stdout


def _write_record(out, record) -> None:
    """The JSON record to ``out``: a file written whole or not at all, or stdout (``-``)."""
    if out == "-":
        sys.stdout.write(to_json(record).rstrip("\n") + "\n")
    else:
        write_text_atomic(out, to_json(record))


def _stop_labels(tour) -> list[str]:
    names = [f"wp {i}" for i in tour.order]
    if tour.start is not None:
        names = ["start", *names]
    labels = [f"{k}: {n}" for k, n in enumerate(names)]
    if tour.closed and len(labels) > 1:
        labels.append("")  # back at the first stop, already labelled
    return labels


def summary(tour, grid) -> str:
    """The lines ``tour`` prints."""
    s = tour.stats
    return (f"tour: {tour.status} on {grid.name or 'map'}, {len(tour.waypoints)} waypoints, "
            f"{'closed' if tour.closed else 'open'}, order by {tour.params['method']}\n"
            f"  W = {tour.cost:.4f}  (L = {tour.length:.4f} m, h = {tour.climb:.4f} m), "
            f"{len(tour.path)} cells, {tour.elapsed_s:.3f} s (legs {s['legs_s']:.3f} s, "
            f"order {s['order_s']:.3f} s), seed {tour.seed}\n"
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


def _run_tsplib(args) -> bool:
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
    inst = read_tsplib(args.map, max_dimension=max_order_nodes())
    check_order_size(inst.dimension, method=args.method, closed=not args.open,
                           what="cities")
    colony = TOUR_PRESETS[args.preset]
    if args.workers:
        colony = replace(colony, workers=args.workers)
    o = solve_order(inst.matrix, closed=not args.open, seed=args.seed, method=args.method,
                    colony=colony, time_limit=args.time_limit)
    order = [int(v) for v in o.sequence]
    length = tour_length(inst.matrix, order, closed=not args.open)
    if not args.quiet:
        print(f"tour: {inst.name} ({inst.dimension} cities, {inst.edge_weight_type}): "
              f"length {length} by {o.method} in {o.elapsed_s:.3f} s, seed {args.seed}",
              file=_human(args))
    if args.out:
        record = {"status": "solved", "name": inst.name, "dimension": inst.dimension,
                  "edge_weight_type": inst.edge_weight_type, "order": order,
                  "length": length, "cost": float(length), "closed": not args.open,
                  "seed": args.seed,
                  "params": {"method": o.method, "requested_method": args.method,
                             "time_limit": args.time_limit, "preset": args.preset,
                             "colony": colony.get_params()},
                  "elapsed_s": o.elapsed_s, "stats": o.stats,
                  "history": {k: v for k, v in o.history.items()}}
        _write_record(args.out, record)
    return True
