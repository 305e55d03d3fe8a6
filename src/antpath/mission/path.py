"""A path mission: one query, from a map to a validated, flyable path, in one function.

:func:`plan_mission` reads top to bottom -- the same steps as ``antpath plan``, which is
this call and its printing:

1. every output target can be written (:func:`~antpath.mission.targets.check_targets`);
2. the map, voxelised as the options say, and the query's ends (or a Moving AI
   scenario, whose rules then apply);
3. the UAV's clearance: obstacles inflated, the ends checked clear (:func:`clear_for_uav`);
4. the query and the planner;
5. solve (compiling the kernels is not timed) and validate: a path that breaks a rule is
   never handed out (:class:`~antpath.validate.PathInvalid`);
6. the flyable waypoints, smoothed.

It writes nothing: :mod:`antpath.mission.record` writes the export, the figures and the
record from the :class:`~antpath.mission.Mission` it returns.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable

from ..colony.rules import COLONY_PARAMS, Param, flat_params
from ..errors import InvalidParameterError
from ..inflate import blocks_no_cell, check_endpoints_clear, inflate
from ..io.maps import load_scene
from ..planners import is_colony, make_planner, warm_up
from ..problem import Problem
from ..progress import Progress
from ..smoothing import smooth
from ..validate import validate_path
from ..viz.style import PLAN_FIGURES
from .options import Endpoints, MissionOptions
from .record import Mission
from .targets import check_targets

__all__ = ["DEFAULT_PLANNER", "check_cost_range", "clear_for_uav", "colony_flag",
           "mission_planner", "plan_mission"]

#: the planner a mission runs unless told otherwise: the paper's modified colony
DEFAULT_PLANNER = "paper"


def _warn(message: str) -> None:
    warnings.warn(message, stacklevel=3)


def plan_mission(map_source, endpoints: Endpoints, options: MissionOptions | None = None,
                 *, planner: str = DEFAULT_PLANNER, colony: dict | None = None,
                 preset: str | None = None, seed: int | None = 0,
                 on_compile: Callable[[], None] | None = None,
                 on_warning: Callable[[str], None] | None = None,
                 show_progress: bool = False) -> Mission:
    """Plan one mission: the steps of the module text, top to bottom.

    Parameters
    ----------
    map_source : str or path
        A map file or a built-in scene name (:func:`antpath.io.load_scene`).
    endpoints : Endpoints
        The start and goal, or a Moving AI scenario.
    options : MissionOptions, optional
    planner : str
        A name of the planner table (:func:`antpath.planner_names`).
    colony, preset : optional
        Colony parameters by flat name (``{"ants": 20}``) and, for ``planner="aco"``, the
        preset they modify (default paper); refused for an exact planner.
    seed : int, optional
    on_compile : callable, optional
        Called when the planner's kernels start compiling (the first run on a machine).
    on_warning : callable, optional
        Gets each warning's text (default :func:`warnings.warn`).
    show_progress : bool
        A progress bar on a terminal.

    Returns
    -------
    Mission
        ``flight`` is the planner's Result (validated); ``flyable`` its smoothed waypoints
        when it found a path.

    Examples
    --------
    >>> m = plan_mission("lab", Endpoints(pair="case1"), planner="astar")
    >>> m.solved, round(m.flight.cost, 4), len(m.flyable.waypoints_m)
    (True, 10.7067, 7)
    """
    options = MissionOptions() if options is None else options
    inputs = {"MAP": map_source, **({"--scen": endpoints.scen} if endpoints.scen else {})}
    check_targets(options, inputs, PLAN_FIGURES)
    scene = load_scene(map_source, resolution=options.resolution, unknown=options.unknown)
    scenario = None
    if endpoints.is_scenario:
        scenario, options = endpoints.scenario(options)
        start, goal = scenario.start, scenario.goal
    else:
        start, goal = endpoints.resolve(scene, map_source=map_source, command="plan")
    grid, inflation = clear_for_uav(scene.grid, {"start": start, "goal": goal}, options,
                                    on_warning=on_warning or _warn)
    cost = options.cost
    check_cost_range(grid, cost.climb_weight)
    problem = Problem(grid, start, goal, corner=options.corner_rule, cost=cost)
    solver = mission_planner(planner, colony or {}, preset)
    warm_up(solver, problem, on_compile=on_compile)
    with Progress(1, f"plan {planner}", quiet=not show_progress) as bar:
        result = solver.solve(problem, seed=seed, callback=bar.colony_callback())
        bar.advance()
    flyable = None
    if result.solved:
        validate_path(problem, result.path, result.cost)
        flyable = smooth(result, options.smooth)
    return Mission(flight=result, options=options, map_source=str(map_source),
                   inflation=inflation, flyable=flyable, scenario=scenario)


def clear_for_uav(grid, ends: dict, options: MissionOptions, *,
                  on_warning: Callable[[str], None] = _warn):
    """``(grid, inflation)``: ``grid`` with obstacles grown by the options' clearance, and
    the record of it (None without a clearance); every end in ``ends`` (name -> cell)
    must stay clear.  Warns when the clearance blocks no cell at this cell size (with
    ``clearance_measure`` centre a clearance of half a cell or less blocks none)."""
    clearance = options.clearance
    if not clearance > 0:
        return grid, None
    measure = options.measure
    if blocks_no_cell(grid, clearance, measure=measure):
        on_warning(f"clearance {clearance:g} m blocks no extra cell at {grid.cell_size:g} m "
                   f"cells with --clearance-measure centre; use --clearance-measure cell "
                   f"for a guarantee at every point")
    inflated = inflate(grid, options.uav_radius, margin=options.margin, measure=measure)
    check_endpoints_clear(grid, inflated, ends, radius=options.uav_radius,
                          margin=options.margin, measure=measure)
    return inflated, {"uav_radius": options.uav_radius, "margin": options.margin,
                      "clearance": clearance, "measure": measure,
                      "cells_blocked": inflated.n_occupied - grid.n_occupied}


def check_cost_range(grid, climb_weight: float) -> None:
    """Refuse a climb weight for which a path's cost W = L + k·h could overflow."""
    bound = grid.n_cells * grid.cell_size * 2.0 * (1.0 + climb_weight)
    if not math.isfinite(bound):
        raise InvalidParameterError(f"--climb-weight {climb_weight:g} on this map makes path "
                                    f"costs overflow; choose a smaller weight")


def _colony_params() -> dict[str, Param]:
    return {**COLONY_PARAMS, **{flat: p for flat, (_, _, p) in flat_params().items()}}


def colony_flag(flat: str) -> str:
    """The command-line flag of the colony parameter ``flat`` (``ants`` -> ``--ants``)."""
    p = _colony_params().get(flat)
    return (p.flag if p is not None and p.flag else None) or "--" + flat.replace("_", "-")


def mission_planner(name: str, colony: dict, preset: str | None = None):
    """The planner ``name`` built with the colony parameters ``colony`` (flat names) and,
    for ``aco``, ``preset``; colony options are refused for a planner that is not a
    colony, and ``preset`` for any but ``aco``."""
    given = dict(colony)
    # ranges are checked by the rule objects themselves when the colony is built
    if not is_colony(name):
        if given or preset:
            flags = ", ".join(sorted(colony_flag(k) for k in given)) or "--preset"
            raise InvalidParameterError(f"{flags}: colony options need --planner aco or a "
                                        f"colony preset, not {name!r}")
        return make_planner(name)
    if preset and name != "aco":
        raise InvalidParameterError(f"--preset needs --planner aco, not {name!r}")
    if name == "aco":
        given["preset_name"] = preset or "paper"
    return make_planner(name, **given)
