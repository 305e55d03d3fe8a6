"""``antpath fly``: a simulated flight into a map discovered on the way (:func:`antpath.fly.fly`).

:func:`run` checks every output target, reads the true map, the prior and the events
(:func:`flight_inputs`), flies, and writes the record, the figures and the view.  The record
is :meth:`antpath.fly.Flight.to_dict` with the map's source added (``docs/fly.md``).
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InvalidParameterError
from ..fly import COLONY_PLANNERS, DEFAULT_REPAIR, REPAIRS, Reset, repair_rule
from ..io.atomic import write_text_atomic
from ..io.maps import load_scene
from ..mission.targets import check_outputs
from ..viz.fly_plots import FLY_FIGURES
from ..viz.style import DEFAULT_FIGURE_FORMATS
from .args import (
    Given,
    add_problem_arguments,
    compile_note,
    figure_formats,
    nonneg_int,
    positive_float,
    resolve_endpoints,
)
from .plan import add_map_options

__all__ = ["add_parser", "flight_inputs", "run", "summary"]

PLANNERS = ("dstar", "astar", "paper", "guided")


def add_parser(sub) -> None:
    """The ``fly`` command and its options."""
    p = sub.add_parser("fly", help="simulate a flight that discovers the map and replans")
    add_problem_arguments(p)
    p.add_argument("--known", metavar="PRIOR",
                   help="the map known at take-off (same shape and cell size as MAP); "
                        "default: nothing known")
    p.add_argument("--sensor-range", type=positive_float, default=8.0, metavar="R",
                   help="sensor range in metres, cell centre to cell centre (default 8)")
    p.add_argument("--fov", type=positive_float, default=360.0, metavar="DEG",
                   help="horizontal field of view around the heading, degrees (default 360)")
    p.add_argument("--planner", choices=PLANNERS, default="dstar",
                   help="dstar (D* Lite, default), astar (repeated from scratch), or the "
                        "colony presets paper / guided (solved again at each replan; see "
                        "--repair)")
    p.add_argument("--repair", choices=tuple(REPAIRS),
                   help=f"what the colony planners keep of their pheromone after a map "
                        f"change: restart (nothing), reset (all but the cells within "
                        f"{Reset().radius} cells of a change) or keep (all); default "
                        f"{DEFAULT_REPAIR.name}; refused for dstar and astar, which have no "
                        f"pheromone")
    p.add_argument("--repair-radius", type=_radius, metavar="CELLS",
                   help=f"with --repair reset: the cells within this many cells (Chebyshev) "
                        f"of a change get their pheromone reset, 0..{Reset.MAX_RADIUS} "
                        f"(default {Reset().radius})")
    p.add_argument("--replan", choices=("on-block", "every-step"), default="on-block",
                   help="replan when the plan crosses a newly known obstacle (default) or "
                        "at every step")
    p.add_argument("--events", metavar="FILE",
                   help="scripted changes of the true map: CSV step,x,y,z,state")
    p.add_argument("--max-steps", type=nonneg_int, metavar="N",
                   help="stop a flight after N moves (default: 4 x the grid's cells)")
    p.add_argument("--seed", type=nonneg_int, default=0, help="colony seed (default 0)")
    p.add_argument("--out", metavar="FILE", help="write the flight record as JSON (- : stdout)")
    p.add_argument("--html", metavar="FILE", help="write an animated 3D view of the flight")
    p.add_argument("--plot", metavar="DIR",
                   help="write figures: flown path vs optimum, replan latency per step")
    p.add_argument("--plot-formats", action=Given, type=figure_formats,
                   default=DEFAULT_FIGURE_FORMATS, metavar="F,...",
                   help="figure formats for --plot (default png,svg)")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    add_map_options(p)


def flight_inputs(args) -> dict:
    """The keyword arguments of :func:`antpath.fly.fly` from the command line: the true
    map, the query, the prior, the events, the sensor and the rules."""
    from ..cost import CostModel
    from ..fly import Sensor, load_prior, read_events
    repair = _repair(args)   # refused before the map is read
    scene = load_scene(args.map, resolution=args.resolution, unknown=args.unknown)
    start, goal = resolve_endpoints(args, scene)
    prior = None
    if args.known:
        prior = load_prior(args.known, scene.grid, label=f"--known {args.known}",
                           what=f"MAP {args.map}", resolution=args.resolution,
                           unknown=args.unknown)
    events = read_events(args.events, scene.grid.shape, goal=goal) if args.events else []
    return {"grid": scene.grid, "start": start, "goal": goal, "prior": prior,
            "sensor": Sensor(args.sensor_range, args.fov), "unknown": args.unknown,
            "planner": args.planner, "replan": args.replan, "events": events,
            "cost": CostModel(climb_weight=args.climb_weight, climb=args.climb),
            "corner": args.corner, "seed": args.seed, "max_steps": args.max_steps,
            "repair": repair,
            "keep_frames": bool(args.html),
            "on_compile": compile_note(args.quiet)}


def _radius(text: str) -> int:
    v = nonneg_int(text)
    if v > Reset.MAX_RADIUS:
        raise argparse.ArgumentTypeError(f"must be <= {Reset.MAX_RADIUS}, got {text!r}")
    return v


def _repair(args):
    """The repair rule of ``--repair`` and ``--repair-radius`` (None: the default),
    refused for a planner with no pheromone (``fly`` refuses it too; this says so before
    the map is read)."""
    for flag, value in (("--repair", args.repair), ("--repair-radius", args.repair_radius)):
        if value is not None and args.planner not in COLONY_PLANNERS:
            raise InvalidParameterError(f"{flag} {value}: the {args.planner} planner has no "
                                        f"pheromone")
    if args.repair_radius is not None:
        if args.repair not in (None, "reset"):
            raise InvalidParameterError(f"--repair-radius {args.repair_radius}: a radius "
                                        f"applies to --repair reset only, not {args.repair}")
    if args.repair is None and args.repair_radius is None:
        return None
    return repair_rule(args.repair or "reset", radius=args.repair_radius)


def run(args) -> bool:
    """Run ``antpath fly``; returns whether the UAV reached the goal."""
    from ..fly import fly
    from ..result import to_json
    check_outputs({"MAP": args.map, "--known": args.known, "--events": args.events},
                  FLY_FIGURES, out=args.out, html=args.html, plot=args.plot,
                  figure_formats=args.plot_formats)
    human = sys.stderr if args.out == "-" else sys.stdout
    inputs = flight_inputs(args)
    flight = fly(**inputs)
    if not args.quiet or flight.status != "solved":
        print(summary(flight), file=human)
    written = []
    if args.plot:
        from ..viz.fly_plots import save_flight_figures
        written += save_flight_figures(inputs["grid"], flight, args.plot,
                                       formats=args.plot_formats)
    if args.html:
        from ..viz.fly_plots import flight_view
        from ..viz.view3d import write_html
        written.append(write_html(flight_view(inputs["grid"], flight), args.html))
    if args.out:
        text = to_json({**flight.to_dict(), "map_source": str(args.map)})
        if args.out == "-":
            sys.stdout.write(text.rstrip("\n") + "\n")
        else:
            written.append(write_text_atomic(args.out, text))
    for p in written if not args.quiet else ():
        print(f"wrote {p}", file=human)
    return flight.status == "solved"


def summary(flight) -> str:
    """The lines ``fly`` prints about a flight."""
    d = flight.to_dict()
    opt = "none (the goal is cut off)" if d["optimum"] is None else f"{d['optimum']:.4f}"
    ratio = "" if d["ratio"] is None else f", flown / optimum {d['ratio']:.4f}"
    t = d["replan_s"]
    lat = "" if t["p50"] is None else (f"; per replan p50 {t['p50'] * 1e3:.2f} ms, p95 "
                                       f"{t['p95'] * 1e3:.2f} ms, max {t['max'] * 1e3:.2f} ms")
    return (f"fly {d['params']['planner']}: {d['status']} after {d['steps']} steps, W = "
            f"{d['cost']:.4f} (L = {d['length']:.4f} m, h = {d['climb']:.4f} m); optimum "
            f"{opt}{ratio}\n  {d['replan_count']} replans, {d['planning_s'] * 1e3:.1f} ms "
            f"planning{lat}")
