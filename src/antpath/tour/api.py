"""Inspection tours on a voxel map: :func:`plan_tour` and what it returns.

``plan_tour`` reads top to bottom: check the waypoints, the exact leg-cost matrix
(:mod:`.legs`), the visiting order (:mod:`.order`: Held-Karp when small, else the ant
colony), the flown legs (A* paths whose costs are the matrix's), the whole flight, and its
validation (:func:`validate_tour`) -- a tour that fails it is never returned.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..cost import CostModel
from ..errors import InvalidParameterError, InvalidProblemError
from ..grid import VoxelGrid
from ..problem import Problem
from ..result import Result, to_plain
from ..space import Space
from ..validate import PathInvalid, validate_path
from .colony import TOUR_PRESETS, TourColony
from .legs import check_waypoints, leg_matrix, leg_path
from .order import check_order_size, solve_order

__all__ = ["RECORD_LEG_COSTS_MAX", "TourResult", "plan_tour", "validate_tour"]

#: the record holds the leg matrix up to this many stops (a million numbers, ~20 MB of
#: JSON); beyond, its n x n numbers would dwarf the flight, and it is left out (null)
RECORD_LEG_COSTS_MAX = 1000


@dataclass(frozen=True, kw_only=True)
class TourResult:
    """One inspection tour: its flight as a :class:`~antpath.result.Result`, the visiting
    order and the legs.

    Attributes
    ----------
    flight : Result
        The whole flight (planner ``"tour"``): its path of cells from the start (or the
        first waypoint) through every waypoint in ``order`` (and back when ``closed``), W,
        L and h (paper eq. 10), the seed, every parameter, the time, the ordering colony's
        history and the tour's counters; its ``leg_ends`` say where each leg ends, so
        smoothing it keeps every waypoint.
    order : list of int
        Waypoint indices (0-based, in input order) in visiting order.
    legs : list of float
        W of each leg in flying order; they sum to ``flight.cost``.
    waypoints : ndarray (n, 3)
        The waypoints as given.
    start : cell or None
        The fixed start, when one was given.
    closed : bool
        The flight returns to its first stop.
    leg_costs : ndarray (m, m)
        The leg matrix the order was found on (start first, when given).
    leg_exact : ndarray of bool, optional
        Where ``leg_costs`` is exact; False: a lower bound the order saw for a leg it never
        flies (candidate legs only).
    """

    flight: Result
    order: list[int]
    legs: list[float]
    waypoints: np.ndarray
    start: tuple[int, int, int] | None
    closed: bool
    leg_costs: np.ndarray = field(repr=False)
    leg_exact: np.ndarray | None = field(default=None, repr=False)

    @property
    def solved(self) -> bool:
        return self.flight.solved

    @property
    def leg_ends(self) -> list[int]:
        """Index in ``flight.path`` where each leg ends (the waypoint it reaches)."""
        return list(self.flight.leg_ends)

    @property
    def stops(self) -> np.ndarray:
        """The cells the flight stops at, in order (start, waypoints, end)."""
        path = self.flight.path
        return path[[0, *self.flight.leg_ends]] if self.flight.leg_ends else path[:1]

    def to_dict(self) -> dict[str, Any]:
        """The JSON record (keys in ``docs/tour.md``)."""
        f = self.flight
        small = len(self.leg_costs) <= RECORD_LEG_COSTS_MAX
        return to_plain({
            "status": f.status, "order": self.order, "path": f.path,
            "cost": f.cost, "length": f.length, "climb": f.climb,
            "legs": self.legs, "leg_ends": self.leg_ends, "seed": f.seed,
            "params": f.params, "elapsed_s": f.elapsed_s,
            "waypoints": self.waypoints, "start": list(self.start) if self.start else None,
            "closed": self.closed, "problem": f.problem.to_dict(),
            "leg_costs": self.leg_costs if small else None, "stats": f.stats,
            "leg_exact": (None if not small
                          else self.leg_exact if self.leg_exact is not None
                          else np.ones(np.shape(self.leg_costs), bool)),
        })


#: a cell index beyond this is outside every grid (and would not fit an int64)
_MAX_INDEX = 2**62


def _cells(waypoints, what: str = "waypoint") -> np.ndarray:
    try:
        w = np.asarray(waypoints)
        ok = w.size > 0 and w.size % 3 == 0 and np.all(np.equal(np.mod(w, 1), 0))
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InvalidProblemError("waypoints must be a non-empty list of x,y,z cells (whole "
                                  "numbers)")
    w = w.reshape(-1, 3)
    if w.dtype == object or not np.all(np.abs(w.astype(float)) < _MAX_INDEX):
        for i, c in enumerate(w):
            if not all(abs(int(v)) < _MAX_INDEX for v in c):
                name = what if len(w) == 1 else f"{what} {i}"
                shown = ",".join(str(int(v)) for v in c)
                raise InvalidProblemError(f"{name} {shown[:80]} is outside any grid")
    return w.astype(np.int64)


def _stops(space: Space, waypoints, start):
    """``(waypoints, stops, names)``: the waypoints as cells, and the tour's stops (the
    start first, when given) with their names, each checked on the space's map."""
    cells = _cells(waypoints)
    names = [f"waypoint {i}" for i in range(len(cells))]
    node_cells, node_names = cells, names
    if start is not None:
        s = _cells(start, "start")
        if len(s) != 1:
            raise InvalidProblemError(f"start must be one x,y,z cell, got {start!r}")
        node_cells = np.concatenate([s, cells])
        node_names = ["start", *names]
    check_waypoints(space, node_cells, node_names)
    return cells, node_cells, node_names


def plan_tour(grid: VoxelGrid, waypoints, *, start=None, closed: bool = True,
              cost: CostModel | None = None, corner: str = "strict", seed: int | None = 0,
              time_limit: float | None = None, method: str = "auto",
              colony: TourColony | None = None, workers: int | None = None,
              legs: str = "auto", progress: Callable[[int, int], None] | None = None
              ) -> TourResult:
    """Plan one flight that visits every waypoint once (and returns, when ``closed``).

    Parameters
    ----------
    grid : VoxelGrid
    waypoints : (n, 3) cells, 0-based
    start : cell, optional
        Where the flight starts (and ends, when closed); default the first waypoint of the
        order found (for a closed tour, waypoint 0).
    closed : bool
        Fly back to the start.
    cost : CostModel, optional
        W = L + k·h; with ``climb_weight > 0`` legs are asymmetric (ascent is charged,
        descent is not) and the order is solved as an asymmetric TSP.
    corner : {"strict", "loose"}
    seed : int, optional
        The colony's seed (recorded also when Held-Karp solves the order).
    time_limit : float, optional
        Seconds the whole tour may take: the leg searches (stopped, with
        :class:`~antpath.tour.legs.LegTimeLimit`, when they need longer) and then the
        colony, which gets what is left.
    method : {"auto", "exact", "colony"}
        ``auto``: Held-Karp for small tours (up to 13 waypoints on an open tour with a
        start, 15 on a closed one), the colony beyond.
    colony : TourColony, optional
        Default the ``mmas`` preset.
    workers : int, optional
        Threads for the leg searches and the ants; default the machine's cores.
    legs : {"auto", "dijkstra", "astar", "candidates"}
        How the exact legs are searched (:mod:`antpath.tour.legs`).  With candidate legs
        the order is first found on a matrix whose other legs are lower bounds; every
        bound the order uses is then searched and the order found again, until it uses
        exact legs only (``stats["legs"]`` counts the rounds and the legs left as bounds,
        ``leg_exact`` marks them).
    progress : callable, optional
        ``progress(done, total)`` after each leg search.

    Raises
    ------
    InvalidProblemError
        A waypoint outside the grid, inside an obstacle, or walled in (named).

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import VoxelGrid, CostModel
    >>> g = VoxelGrid(np.zeros((5, 5, 1), bool))
    >>> t = plan_tour(g, [(4, 4, 0), (0, 0, 0), (4, 0, 0), (0, 4, 0)],
    ...               cost=CostModel(climb_weight=0))
    >>> t.order, round(t.flight.cost, 6), len(t.legs)
    ([0, 3, 1, 2], 16.0, 4)
    """
    t0 = time.perf_counter()
    space = Space(grid, cost=cost if cost is not None else CostModel(), corner=corner)
    cells, node_cells, node_names = _stops(space, waypoints, start)
    # an ordering this machine or the method cannot do is refused before any leg is searched
    check_order_size(len(node_cells), method=method, closed=closed, what="tour stops")
    deadline = None if time_limit is None else t0 + float(time_limit)
    legs = leg_matrix(space, node_cells, node_names, workers=workers, strategy=legs,
                      deadline=deadline, progress=progress)
    col = colony or _mmas(workers)
    ordering, flights, rounds = _order_on_exact_legs(legs, start is not None, closed, seed,
                                                     method, col, deadline)
    t_paths = time.perf_counter()
    path, leg_w, leg_ends = _fly(space, node_cells, node_names, legs.costs, flights,
                                 int(ordering.sequence[0]))
    flight_problem = Problem(space, tuple(path[0]), tuple(path[-1]))
    result = _tour_result(
        flight_problem, path, leg_w, leg_ends, legs=legs, ordering=ordering, rounds=rounds,
        waypoints=cells, start=node_cells[0] if start is not None else None, closed=closed,
        seed=seed, method=method, time_limit=time_limit, colony=col, t0=t0, t_paths=t_paths)
    validate_tour(result)
    return result


def _tour_result(flight_problem: Problem, path, leg_w, leg_ends, *, legs, ordering, rounds,
                 waypoints, start, closed, seed, method, time_limit, colony, t0, t_paths):
    """The tour's record: its flight as a Result (parameters, counters, the ordering's
    history, where each leg ends), the order and the legs."""
    cost, corner = flight_problem.cost, flight_problem.corner
    parts = cost.path_cost(path, flight_problem.grid.cell_size)
    params = {"method": ordering.method, "requested_method": method,
              "time_limit": time_limit, "closed": closed, "corner": corner,
              **cost.to_dict(), "colony": colony.get_params()}
    stats = {"legs_s": legs.elapsed_s, "order_s": ordering.elapsed_s,
             "paths_s": time.perf_counter() - t_paths, "expanded": legs.expanded,
             "workers": legs.workers, "leg_matrix_symmetric": legs.symmetric,
             "legs": {**legs.stats(), "lazy_rounds": rounds},
             "order_cost": ordering.cost, **ordering.stats}
    flight = Result(
        status="solved", planner="tour", problem=flight_problem, path=path,
        cost=float(sum(leg_w)), length=parts.length, climb=parts.climb, seed=seed,
        params=params, elapsed_s=time.perf_counter() - t0, history=ordering.history,
        stats=stats, leg_ends=tuple(leg_ends))
    offset = 1 if start is not None else 0
    order = [v - offset for v in (int(x) for x in ordering.sequence) if v >= offset]
    return TourResult(
        flight=flight, order=order, legs=leg_w, waypoints=waypoints,
        start=tuple(int(v) for v in start) if start is not None else None,
        closed=closed, leg_costs=legs.costs, leg_exact=legs.exact.copy())


def _mmas(workers: int | None) -> TourColony:
    """The default ordering colony (``mmas``), on ``workers`` threads when given."""
    col = TOUR_PRESETS["mmas"]
    return col if workers is None else replace(col, workers=workers)


def _fly(space: Space, node_cells, node_names, costs, flights, first: int):
    """The flown legs' paths joined: ``(path, leg costs W, leg ends in path)``; each leg's
    path must cost what the leg matrix says."""
    cost, cell_size = space.cost, space.grid.cell_size
    pieces, leg_w, leg_ends = [node_cells[first][None, :]], [], []
    n_path = 1
    for a, b in flights:
        p = leg_path(space, node_cells[a], node_cells[b])
        if len(p) == 0:  # the matrix said reachable: a kernel disagreement, never bad input
            raise PathInvalid(f"no leg path from {node_names[a]} to {node_names[b]}")
        w = cost.path_cost(p, cell_size).cost
        if not math.isclose(w, costs[a, b], rel_tol=1e-9, abs_tol=1e-9):
            raise PathInvalid(f"leg {node_names[a]} -> {node_names[b]} costs {w!r}, the leg "
                              f"matrix says {costs[a, b]!r}")
        leg_w.append(w)
        pieces.append(p[1:])
        n_path += len(p) - 1
        leg_ends.append(n_path - 1)
    return np.concatenate(pieces).astype(np.int64), leg_w, leg_ends


def _flights(sequence, closed: bool) -> list[tuple[int, int]]:
    seq = [int(v) for v in sequence]
    flights = list(zip(seq[:-1], seq[1:], strict=True))
    if closed and len(seq) > 1:
        flights.append((seq[-1], seq[0]))
    return flights


def _order_on_exact_legs(legs, fixed_start: bool, closed: bool, seed, method, colony,
                         deadline):
    """The order, found again until every leg it flies is exact: ``(ordering, flights,
    rounds)``.

    With candidate legs some entries of ``legs.costs`` are lower bounds.  After each
    order, the bounds it flies are searched (each can only rise) and the order is found
    again on the updated matrix; it ends when the order flies exact legs only, so the
    tour's cost is a sum of exact legs.  Every round makes at least one more leg exact, so
    it ends.  With a full matrix this is one round.
    """
    rounds, order_s = 0, 0.0
    while True:
        limit = None
        if deadline is not None:
            limit = max(0.05, deadline - time.perf_counter())
        ordering = solve_order(legs.costs, start=0 if fixed_start or closed else None,
                               closed=closed, seed=seed, method=method, colony=colony,
                               time_limit=limit)
        rounds += 1
        order_s += ordering.elapsed_s
        flights = _flights(ordering.sequence, closed)
        if not legs.make_exact(flights):
            return replace(ordering, elapsed_s=order_s), flights, rounds


def validate_tour(tour: TourResult, *, rel_tol: float = 1e-9) -> float:
    """Check a tour against its map and rules; return its recomputed cost W.

    The whole flight must pass :func:`~antpath.validate.validate_path` (26 moves, free
    cells, the corner rule) with its reported cost; it must stop at every waypoint, in
    ``order``, each exactly once, at the start first (and last, when closed); its legs
    must sum to its cost.

    Raises
    ------
    PathInvalid
    """
    f = tour.flight
    w = validate_path(f.problem, f.path, f.cost, rel_tol=rel_tol)
    n = len(tour.waypoints)
    if sorted(tour.order) != list(range(n)):
        raise PathInvalid(f"order {tour.order} does not visit each of {n} waypoints once")
    stops = [tuple(int(v) for v in c) for c in tour.stops]
    want = [tuple(int(v) for v in tour.waypoints[i]) for i in tour.order]
    if tour.start is not None:
        want = [tuple(tour.start), *want]
    if tour.closed and len(want) > 1:
        want.append(want[0])
    if stops != want:
        raise PathInvalid(f"the flight stops at {stops}, not at the waypoints in order "
                          f"{want}")
    if not math.isclose(sum(tour.legs), w, rel_tol=rel_tol, abs_tol=1e-9):
        raise PathInvalid(f"legs sum to {sum(tour.legs)!r}, the flight costs {w!r}")
    if len(tour.legs) != len(tour.leg_ends):
        raise InvalidParameterError("one leg end per leg")
    return w
