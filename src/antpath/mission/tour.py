"""A tour mission: one flight through many waypoints, through the steps of a path mission.

:func:`fly_tour` reads top to bottom -- ``antpath tour`` is this call and its printing:
every output target, the map, the waypoints, the UAV's clearance
(:func:`~antpath.mission.path.clear_for_uav`, shared with a path mission), the tour
(:func:`antpath.tour.plan_tour`: exact legs, the order, the validated flight), the flyable
waypoints smoothed leg by leg (:func:`antpath.smoothing.smooth_tour`: no waypoint is cut
off).  It writes nothing (see :mod:`antpath.mission.record`).

:func:`order_tsplib` orders a TSPLIB instance's cities instead, and records ``order`` and
TSPLIB's integer ``length``.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from ..cores import usable_cores
from ..errors import InvalidParameterError
from ..io.maps import load_scene
from ..io.text import read_text_limited
from ..io.tsplib import read_tsplib, tour_length
from ..planners import on_first_compile
from ..progress import Progress
from ..smoothing import smooth_tour
from ..tour import TOUR_PRESETS, plan_tour, solve_order
from ..tour.order import check_order_size, max_order_nodes
from ..viz.style import TOUR_FIGURES
from .options import MissionOptions
from .path import clear_for_uav
from .record import Mission
from .targets import check_targets

__all__ = ["MAX_WAYPOINT_BYTES", "cap_workers", "fly_tour", "order_tsplib", "read_waypoints"]

#: the largest waypoint file read (10,000 waypoints take about 150 KB)
MAX_WAYPOINT_BYTES = 16 << 20
_INTEGER = re.compile(r"[+-]?[0-9]+")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_ .()/-]*")


def _warn(message: str) -> None:
    warnings.warn(message, stacklevel=3)


def fly_tour(map_source, options: MissionOptions | None = None, *, waypoints=(),
             waypoints_file=None, start=None, closed: bool = True, seed: int | None = 0,
             time_limit: float | None = None, method: str = "auto", legs: str = "auto",
             preset: str = "mmas", workers: int = 0,
             on_warning: Callable[[str], None] | None = None,
             show_progress: bool = False,
             on_compile: Callable[[], None] | None = None) -> Mission:
    """Plan one tour mission: the steps of the module text, top to bottom.

    ``waypoints_file`` (read by :func:`read_waypoints`) comes first, then ``waypoints``;
    ``start``, ``closed``, ``seed``, ``time_limit``, ``method`` and ``legs`` are
    :func:`antpath.tour.plan_tour`'s; ``preset`` names the ordering colony
    (:data:`antpath.tour.TOUR_PRESETS`), ``workers`` its threads and the leg searches'
    (0: every core).  ``on_compile()`` is called once if numba starts compiling the
    tour's kernels (the first tour on a machine), before the wait.  Returns a
    :class:`~antpath.mission.Mission` whose ``tour`` is the
    :class:`~antpath.tour.TourResult` and ``flight`` its flight.

    Examples
    --------
    >>> m = fly_tour("lab", waypoints=[(7, 1, 0), (2, 6, 1), (1, 9, 0)])
    >>> m.tour.order, m.flyable is None
    ([0, 2, 1], True)
    """
    options = MissionOptions() if options is None else options
    check_targets(options, {"MAP": map_source, "--waypoints": waypoints_file}, TOUR_FIGURES)
    scene = load_scene(map_source, resolution=options.resolution, unknown=options.unknown)
    cells = (read_waypoints(waypoints_file) if waypoints_file else []) + list(waypoints)
    if not cells:
        raise InvalidParameterError("antpath tour: no waypoints: give --waypoints W.csv or "
                                    "--waypoint X,Y,Z")
    ends = {f"waypoint {i}": c for i, c in enumerate(cells)}
    if start is not None:
        ends = {"start": start, **ends}
    grid, inflation = clear_for_uav(scene.grid, ends, options,
                                    on_warning=on_warning or _warn)
    colony = TOUR_PRESETS[preset]
    if workers:
        colony = replace(colony, workers=workers)
    with Progress(0, "legs", quiet=not show_progress, unit="search") as bar, \
            on_first_compile(on_compile):
        tour = plan_tour(grid, cells, start=start, closed=closed, cost=options.cost,
                         corner=options.corner_rule, seed=seed, time_limit=time_limit,
                         method=method, colony=colony, workers=workers or None, legs=legs,
                         progress=bar.update_to)
    flyable = None
    if options.smooth != "none" or options.export:
        flyable = smooth_tour(tour, options.smooth)
    return Mission(flight=tour.flight, options=options, map_source=str(map_source),
                   inflation=inflation, flyable=flyable, tour=tour)


def cap_workers(workers: int, *, on_warning: Callable[[str], None] = _warn) -> int:
    """``workers`` capped at this machine's cores (with a warning): more threads than
    cores only wait for each other."""
    cores = usable_cores()
    if workers > cores:
        on_warning(f"--workers {workers} is more than this machine's {cores} cores; using "
                   f"{cores}")
        return cores
    return workers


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


def order_tsplib(path, *, closed: bool = True, seed: int | None = 0, method: str = "auto",
                 preset: str = "mmas", workers: int = 0,
                 time_limit: float | None = None,
                 on_compile: Callable[[], None] | None = None) -> tuple[dict, str]:
    """Order the cities of the TSPLIB file ``path``: ``(record, line)``, the JSON record
    (``docs/tour.md``) and the one line that says what was found.  ``on_compile()`` as
    for :func:`fly_tour`."""
    inst = read_tsplib(path, max_dimension=max_order_nodes())
    check_order_size(inst.dimension, method=method, closed=closed, what="cities")
    colony = TOUR_PRESETS[preset]
    if workers:
        colony = replace(colony, workers=workers)
    with on_first_compile(on_compile):
        o = solve_order(inst.matrix, closed=closed, seed=seed, method=method, colony=colony,
                        time_limit=time_limit)
    order = [int(v) for v in o.sequence]
    length = tour_length(inst.matrix, order, closed=closed)
    line = (f"tour: {inst.name} ({inst.dimension} cities, {inst.edge_weight_type}): "
            f"length {length} by {o.method} in {o.elapsed_s:.3f} s, seed {seed}")
    record = {"status": "solved", "name": inst.name, "dimension": inst.dimension,
              "edge_weight_type": inst.edge_weight_type, "order": order,
              "length": length, "cost": float(length), "closed": closed, "seed": seed,
              "params": {"method": o.method, "requested_method": method,
                         "time_limit": time_limit, "preset": preset,
                         "colony": colony.get_params()},
              "elapsed_s": o.elapsed_s, "stats": o.stats,
              "history": {k: v for k, v in o.history.items()}}
    return record, line
