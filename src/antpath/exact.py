"""Exact planners: A* and Dijkstra over the same moves and cost as the colony.

Both run in the compiled kernel :func:`antpath._kernels.best_first_search`; A* uses the
consistent lower bound of :meth:`antpath.cost.CostModel.lower_bound` (3D octile distance
plus k times the remaining climb), so both return the optimum W, or the status
``"no_path"`` as a proof that the goal is unreachable.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import _kernels
from .errors import InvalidParameterError
from .problem import Problem
from .result import Result

__all__ = ["AStar", "Dijkstra", "solve_exact", "cost_to_go"]


def solve_exact(problem: Problem, *, heuristic: bool = True):
    """Run the exact kernel; return ``(path_cells (n, 3), cost W, expanded)``."""
    state, g, parent = problem.space.search_arrays()
    flat, cost, expanded = _kernels.best_first_search(
        problem.tables, *problem.space.bound_terms, heuristic, state, g, parent)
    return problem.from_flat(flat).reshape(-1, 3), float(cost), int(expanded)


def cost_to_go(problem: Problem) -> np.ndarray:
    """Exact cost W from every cell to the goal, as an array shaped like the grid.

    Unreachable and occupied cells hold ``inf``.
    """
    dist = _kernels.cost_to_go(problem.tables)
    return dist.reshape(problem.padded_shape, order="F")[1:-1, 1:-1, 1:-1]


class _ExactPlanner:
    name = ""
    _heuristic = True

    def __init__(self, **params):
        if params:
            raise InvalidParameterError(
                f"{self.name} takes no parameters, got {', '.join(sorted(params))}")

    def get_params(self) -> dict:
        return {}

    def solve(self, problem: Problem, *, seed: int | None = None, callback=None) -> Result:
        """Find an optimal path.  ``seed`` is recorded only; ``callback`` is unused."""
        if not isinstance(problem, Problem):
            raise InvalidParameterError(
                f"solve() needs a Problem, got {type(problem).__name__}")
        t0 = time.perf_counter()
        path, cost, expanded = solve_exact(problem, heuristic=self._heuristic)
        elapsed = time.perf_counter() - t0
        if len(path) == 0:
            return Result(status="no_path", planner=self.name, problem=problem,
                          path=np.empty((0, 3), np.int64), cost=math.nan, length=math.nan,
                          climb=math.nan, seed=seed, params=self.get_params(),
                          elapsed_s=elapsed, stats={"expanded": expanded})
        parts = problem.cost.path_cost(path, problem.space.cell_size)
        return Result(status="solved", planner=self.name, problem=problem, path=path,
                      cost=cost, length=parts.length, climb=parts.climb, seed=seed,
                      params=self.get_params(), elapsed_s=elapsed,
                      stats={"expanded": expanded})

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class AStar(_ExactPlanner):
    """A* search with a consistent heuristic; returns an optimal path or ``no_path``.

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import VoxelGrid, Problem
    >>> p = Problem(VoxelGrid(np.zeros((3, 3, 1), bool)), (0, 0, 0), (2, 2, 0))
    >>> r = AStar().solve(p)
    >>> r.status, round(r.cost, 6)
    ('solved', 2.828427)
    """

    name = "astar"
    _heuristic = True


class Dijkstra(_ExactPlanner):
    """Dijkstra's algorithm (A* with a zero heuristic); an independent exact yardstick."""

    name = "dijkstra"
    _heuristic = False
