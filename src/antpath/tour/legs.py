"""Exact legs between waypoints: the leg-cost matrix and the flown legs' paths.

Row ``a`` of the matrix is one Dijkstra from waypoint ``a`` that stops once every later
waypoint is settled (:func:`antpath._kernels.dijkstra_to_targets`); rows run on several
threads, since the kernel releases the GIL.  Under the climb weight the cost of a -> b
(ascent charged) is not that of b -> a, so the matrix is asymmetric; its lower triangle
follows exactly from the upper one (see :func:`leg_matrix`).  A leg's path is an A* query on
the same tables (:func:`antpath._kernels.best_first_search`), and its cost is the matrix's.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .. import _kernels
from ..errors import InvalidProblemError
from ..grid import VoxelGrid
from ..problem import Problem
from .colony import _default_workers

__all__ = ["LegMatrix", "leg_matrix", "leg_path", "check_waypoints"]


class _Workspace(threading.local):
    def __init__(self):
        self.arrays = None

    def get(self, n):
        if self.arrays is None or self.arrays[0].shape[0] != n:
            self.arrays = (np.zeros(n, np.uint8), np.empty(n, np.float64),
                           np.empty(n, np.int64))
        return self.arrays


_WORKSPACE = _Workspace()


class LegMatrix:
    """Leg costs between the nodes of a tour (``costs[a, b]``: a -> b) on one problem's
    tables, and the time and work they took."""

    def __init__(self, problem: Problem, cells: np.ndarray, costs: np.ndarray,
                 elapsed_s: float, expanded: int, workers: int):
        self.problem = problem
        self.cells = cells
        self.costs = costs
        self.elapsed_s = elapsed_s
        self.expanded = expanded
        self.workers = workers

    @property
    def symmetric(self) -> bool:
        return bool(np.array_equal(self.costs, self.costs.T))


def _fmt(cell) -> str:
    return ",".join(str(int(v)) for v in cell)


def check_waypoints(grid: VoxelGrid, cells, names) -> None:
    """Refuse a cell outside the grid or inside an obstacle, naming it."""
    g = grid
    for name, c in zip(names, cells, strict=True):
        c = tuple(int(v) for v in c)
        if not g.contains(c):
            raise InvalidProblemError(f"{name} {_fmt(c)} is outside the "
                                      f"{'x'.join(map(str, g.shape))} grid")
        if g.occupancy[c]:
            raise InvalidProblemError(f"{name} {_fmt(c)} is inside an obstacle")


def _row(problem: Problem, source_flat: int, targets: np.ndarray):
    state, g, _ = _WORKSPACE.get(problem.blocked.shape[0])
    tables = problem.tables._replace(start=source_flat)
    return _kernels.dijkstra_to_targets(tables, targets, state, g)


def leg_matrix(problem: Problem, cells, names, *, workers: int | None = None) -> LegMatrix:
    """Exact leg costs between ``cells`` under ``problem``'s moves, corner rule and cost.

    Raises
    ------
    InvalidProblemError
        When some cells cannot reach the others (walled in), naming them.
    """
    t0 = time.perf_counter()
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    check_waypoints(problem.grid, cells, names)
    flat = problem.to_flat(cells).reshape(-1)
    targets, where = np.unique(flat, return_inverse=True)
    n = len(cells)
    workers = max(1, min(workers or _default_workers(), n))
    # the first row alone: it shows which cells are cut off before the others are searched
    first, expanded = _row(problem, int(flat[0]), targets)
    reach = np.isfinite(first[where])
    if not reach.all():
        cut = [i for i in range(n) if not reach[i]]
        if 2 * len(cut) > n:  # the first one is the one walled in
            cut = [i for i in range(n) if reach[i]]
        what = ", ".join(f"{names[i]} ({_fmt(cells[i])})" for i in cut)
        raise InvalidProblemError(f"unreachable: {what} cannot be reached from the other "
                                  f"waypoints (walled in)")
    costs = np.full((n, n), np.nan)
    costs[0] = first[where]
    # One search per pair suffices: legality is symmetric and a path reversed keeps its
    # length L while its ascent becomes its descent, ascent - descent being the net climb
    # dz of any path from a to b; so W(b -> a) = W(a -> b) - k dz cell_size under "ascent"
    # and W(b -> a) = W(a -> b) under "abs".  Row i searches only the waypoints after i.
    z = cells[:, 2].astype(float) * problem.grid.cell_size
    k = problem.cost.climb_weight if problem.cost.climb == "ascent" else 0.0

    def row(i):
        later = np.unique(flat[i + 1:])
        return i, later, _row(problem, int(flat[i]), later)

    todo = [i for i in range(1, n - 1)]
    if workers > 1 and len(todo) > 1:
        with ThreadPoolExecutor(workers) as pool:
            rows = list(pool.map(row, todo))
    else:
        rows = [row(i) for i in todo]
    for i, later, (dist, exp) in rows:
        expanded += int(exp)
        costs[i, i + 1:] = dist[np.searchsorted(later, flat[i + 1:])]
    for i in range(n):
        for j in range(i + 1, n):
            costs[j, i] = costs[i, j] - k * (z[j] - z[i])
    np.fill_diagonal(costs, 0.0)
    return LegMatrix(problem, cells, costs, time.perf_counter() - t0, int(expanded), workers)


def leg_path(problem: Problem, a, b) -> np.ndarray:
    """An optimal path from cell ``a`` to cell ``b`` (A*), shape (n, 3)."""
    state, g, parent = _WORKSPACE.get(problem.blocked.shape[0])
    tables = problem.tables._replace(start=problem.to_flat(a), goal=problem.to_flat(b))
    flat, _, _ = _kernels.best_first_search(
        tables, problem.grid.cell_size, problem.cost.climb_weight,
        problem.cost.climb == "abs", True, state, g, parent)
    return problem.from_flat(flat).reshape(-1, 3)
