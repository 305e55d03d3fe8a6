"""CLI for real maps and flyable paths: ``plan --resolution/--unknown`` (map voxelisation),
``--uav-radius/--margin`` (obstacle inflation), ``--smooth``, ``--export/--home/--heading``,
and the ``voxelize`` command.  A thin layer over :mod:`antpath.io`, :mod:`antpath.inflate`,
:mod:`antpath.smooth` and :mod:`antpath.export`."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from . import cli
from .errors import InvalidParameterError, InvalidProblemError
from .export import (
    EXPORT_SUFFIXES,
    FIRMWARE_TYPES,
    GeoReference,
    check_export_target,
    export_waypoints,
)
from .inflate import MEASURES, distance_to_obstacles, inflate
from .io.maps import load_scene, save_map
from .io.octomap import UNKNOWN_MODES
from .io.pointcloud import DeferredScene
from .io.scene import Scene
from .smooth import SMOOTHERS, smooth


def _home(text: str) -> GeoReference:
    try:
        return GeoReference.parse(text)
    except InvalidParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_map_options(p) -> None:
    p.add_argument("--resolution", type=cli.positive_float, metavar="M",
                   help="cell size in metres to voxelise an OctoMap (.bt/.ot, default: the "
                        "tree's) or a point cloud (.ply/.pcd/.xyz, default: its antpath grid "
                        "comment, else 0.1)")
    p.add_argument("--unknown", choices=UNKNOWN_MODES, default="free",
                   help="OctoMap space no leaf covers: free (default) or occupied")


def _plan_options(plan) -> None:
    g = plan.add_argument_group("real maps, UAV size, smoothing and export")
    _add_map_options(g)
    g.add_argument("--uav-radius", type=cli.nonneg_float, default=0.0, metavar="R",
                   help="UAV radius in metres: obstacles are inflated by R + margin; with "
                        "the default --clearance-measure centre the clearance is guaranteed "
                        "at cell centres only (a clearance of half a cell or less blocks no "
                        "cell), use --clearance-measure cell for every point of a cell")
    g.add_argument("--margin", type=cli.nonneg_float, default=0.0, metavar="M",
                   help="extra safety margin in metres (default 0)")
    g.add_argument("--clearance-measure", choices=MEASURES, default="centre",
                   help="what keeps the clearance: each free cell's centre (default) or "
                        "every point of it (cell)")
    g.add_argument("--smooth", choices=SMOOTHERS, default="none",
                   help="smooth the path: shortcut (any-angle line of sight) or spline "
                        "(curvature-continuous); default none")
    g.add_argument("--export", metavar="FILE",
                   help=f"write the waypoints; format by suffix: {', '.join(EXPORT_SUFFIXES)}")
    g.add_argument("--home", type=_home, metavar="LAT,LON,ALT",
                   help="geodetic position of the map origin (degrees, degrees, metres AMSL), "
                        "needed for .plan and .waypoints")
    g.add_argument("--heading", type=cli.any_float, default=0.0, metavar="DEG",
                   help="bearing of the map's +x axis, degrees clockwise from north "
                        "(default 0)")
    g.add_argument("--firmware", choices=tuple(FIRMWARE_TYPES), default="px4",
                   help="firmwareType written into a .plan (default px4)")


_WHERE = {"resolution": "the voxelisation options apply to OctoMap (.bt, .ot) and "
                        "point-cloud (.ply, .pcd, .xyz) maps only",
          "unknown": "it applies to OctoMap (.bt, .ot) maps only"}


def _given_map_options(resolution=None, unknown="free") -> dict:
    """The voxelisation options the user actually set (``--unknown free`` is the default)."""
    opts = {}
    if resolution is not None:
        opts["resolution"] = resolution
    if unknown != "free":
        opts["unknown"] = unknown
    return opts


def apply_map_options(source, scene: Scene, *, resolution=None, unknown="free") -> Scene:
    """``scene`` (loaded from ``source``) voxelised with ``--resolution`` / ``--unknown``.

    Point clouds and OctoMaps load as a :class:`DeferredScene` that is voxelised on first
    use, so the options take effect at the first (and only) voxelisation: a cloud far too
    large for the default 0.1 m still loads at 10 m.  An option the map cannot take (any
    on a voxel map, ``--unknown`` on a point cloud) is refused, never silently ignored.
    """
    opts = _given_map_options(resolution, unknown)
    takes = scene.options if isinstance(scene, DeferredScene) else ()
    for key in opts:
        if key not in takes:
            raise InvalidParameterError(f"--{key} does not apply to {source}: "
                                        f"{_WHERE[key]}")
    if not isinstance(scene, DeferredScene):
        return scene
    grid = scene.voxelise(**opts) if opts else scene.grid
    return Scene(grid, scene.description, scene.pairs)


def load_with_options(source, *, resolution=None, unknown="free") -> Scene:
    """Load a map, voxelising OctoMaps and point clouds at ``resolution`` (refusing options
    that do not apply to the map, see :func:`apply_map_options`)."""
    return apply_map_options(source, load_scene(source), resolution=resolution,
                             unknown=unknown)


def _plan_scene(args, scene: Scene) -> Scene:
    if args.export:  # before any planning time is spent
        check_export_target(args.export, args.home)
        cli.check_output_path(args.export)
    scene = apply_map_options(args.map, scene, resolution=getattr(args, "resolution", None),
                              unknown=getattr(args, "unknown", "free"))
    clearance = args.uav_radius + args.margin
    args.mission_inflation = None
    if clearance <= 0:
        return scene
    grid = scene.grid
    if args.clearance_measure == "centre" and clearance <= grid.cell_size / 2:
        print(f"warning: clearance {clearance:g} m blocks no extra cell at {grid.cell_size:g} "
              f"m cells with --clearance-measure centre; use --clearance-measure cell for a "
              f"guarantee at every point", file=sys.stderr)
    inflated = inflate(grid, args.uav_radius, margin=args.margin,
                       measure=args.clearance_measure)
    start, goal = cli.resolve_endpoints(args, scene)
    for what, cell in (("start", start), ("goal", goal)):
        c = tuple(int(v) for v in cell)
        if grid.contains(c) and not grid.occupancy[c] and inflated.occupancy[c]:
            d = distance_to_obstacles(grid, c, measure=args.clearance_measure)
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} is inside the inflated zone: its "
                f"{args.clearance_measure} is "
                f"{d:.3f} m from the nearest obstacle, less than the clearance "
                f"{clearance:g} m (uav radius {args.uav_radius:g} m + margin "
                f"{args.margin:g} m)")
    args.mission_inflation = {"uav_radius": args.uav_radius, "margin": args.margin,
                              "clearance": clearance, "measure": args.clearance_measure,
                              "cells_blocked": inflated.n_occupied - grid.n_occupied}
    return replace(scene, grid=inflated)


def _plan_result(args, result, scene) -> None:
    if getattr(args, "mission_inflation", None):
        result.stats["inflation"] = args.mission_inflation
    method = getattr(args, "smooth", "none")
    if not result.solved:
        if args.export:
            print(f"antpath: no path, nothing exported to {args.export}", file=sys.stderr)
        return
    path = smooth(result, method)
    if method != "none":
        result.stats["smoothing"] = path.to_dict()
        if not args.quiet:
            print(f"smoothed ({method}): {len(result.path)} cells -> {len(path.waypoints_m)} "
                  f"waypoints, L {path.length_before:.3f} -> {path.length:.3f} m, "
                  f"h {path.climb_before:.3f} -> {path.climb:.3f} m")
    if args.export:
        geo = replace(args.home, heading_deg=args.heading) if args.home else None
        export_waypoints(path, args.export, geo=geo, firmware=args.firmware)
        if not args.quiet:
            print(f"exported {len(path.waypoints_m)} waypoints to {args.export}")


# ------------------------------------------------------------------ voxelize
def _setup_voxelize(sub) -> None:
    p = sub.add_parser("voxelize", help="convert an OctoMap or point cloud to a voxel map at a "
                                        "chosen resolution")
    p.add_argument("source", metavar="IN", help="map file (.bt, .ot, .ply, .pcd, .xyz, ...)")
    p.add_argument("target", metavar="OUT", help="output map file (format by suffix)")
    _add_map_options(p)


def _run_voxelize(args) -> int:
    cli.check_output_path(args.target)
    scene = load_with_options(args.source, resolution=args.resolution, unknown=args.unknown)
    save_map(scene.grid, args.target, scene=scene)
    g = scene.grid
    print(f"wrote {args.target}: {'x'.join(map(str, g.shape))} cells of {g.cell_size:g} m, "
          f"{g.n_occupied} occupied")
    return cli.EXIT_OK


cli.PLAN_OPTION_HOOKS.append(_plan_options)
cli.PLAN_SCENE_HOOKS.append(_plan_scene)
cli.PLAN_RESULT_HOOKS.append(_plan_result)
cli.register_command("voxelize", _setup_voxelize, _run_voxelize)
