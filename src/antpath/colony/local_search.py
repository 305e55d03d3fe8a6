"""Local search beyond the paper: exact re-optimisation of a path inside a corridor.

:func:`corridor_search` cuts the cells within a Chebyshev radius of a path out of the map and
runs A* there, so the result is never worse than the path itself (which lies inside).
"""

from __future__ import annotations

import numpy as np

from ..exact import AStar
from ..grid import VoxelGrid
from ..problem import Problem

__all__ = ["corridor_search"]


def corridor_search(problem: Problem, flat_cells: np.ndarray, radius: int):
    """Exact optimum inside the cells within ``radius`` (Chebyshev) of a path.

    Parameters
    ----------
    problem : Problem
        The query the path answers.
    flat_cells : ndarray of int64
        The path as flat cells of ``problem``'s padded layout.
    radius : int
        Corridor half-width in cells.

    Returns
    -------
    tuple or None
        ``(flat_cells, cost)`` of the corridor optimum, or ``None`` if none is found.
    """
    cells = problem.from_flat(flat_cells).reshape(-1, 3)
    shape = np.asarray(problem.grid.shape)
    lo = np.maximum(cells.min(axis=0) - radius, 0)
    hi = np.minimum(cells.max(axis=0) + radius + 1, shape)
    sub = problem.grid.occupancy[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
    corridor = np.zeros(sub.shape, bool)
    rel = cells - lo
    for c in rel:
        a = np.maximum(c - radius, 0)
        b = c + radius + 1
        corridor[a[0]:b[0], a[1]:b[1], a[2]:b[2]] = True
    sub_grid = VoxelGrid(sub | ~corridor, cell_size=problem.grid.cell_size)
    sub_problem = Problem(sub_grid, tuple(rel[0]), tuple(rel[-1]), cost=problem.cost,
                          corner=problem.corner)
    r = AStar().solve(sub_problem)
    if not r.solved:
        return None
    return problem.to_flat(r.path + lo), r.cost
