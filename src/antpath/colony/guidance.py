"""Guidance beyond the paper: the visibility of the ``guided`` preset, from a cost-to-go field
on a coarsened grid.

The map is cut into blocks of ``b``³ cells; a block is free when any of its cells is.  An
exact reverse Dijkstra on that coarse graph (26 moves, loose corners, the problem's cost
model on blocks ``b`` cells wide) gives each block's cost-to-go to the goal's block, and an
ant weighs a candidate cell ``j`` by ``eta_j = 1 / h_j`` with
``h_j = cost-to-go(B(j)) + |j - anchor(B(j))|`` (in cells), the anchor being the block's
centre, or the goal itself in the goal's block.  So ``eta`` sees around obstacles at the
resolution of a block, at about 1/b³ of the cost of an exact search of the full map (the
search also stops once it has settled 1.5 x the start's cost-to-go plus 4 blocks).  The run
starts from :func:`coarse_route_path`, the exact optimum inside the tube of cells within
``2 b`` of the coarse route (steepest descent of the field).  Every path is still an ant's
tour or a corridor optimum, so no result can be below the exact optimum.
"""

from __future__ import annotations

import numpy as np

from .. import _kernels
from ..grid import VoxelGrid
from ..problem import Problem
from ..space import Space

__all__ = ["coarse_guide", "coarse_route_path"]

#: far beyond any cost-to-go: the h of blocks the coarse search cannot reach
_UNREACHABLE = 1e9
#: the coarse search settles blocks up to SLACK_FACTOR x the start's cost-to-go plus
#: SLACK_BLOCKS blocks: enough for every route that can compete with the best
SLACK_FACTOR, SLACK_BLOCKS = 1.5, 4


def coarse_guide(problem: Problem, block: int) -> tuple[np.ndarray, int, int]:
    """The guide table of ``problem`` for blocks of ``block`` cells a side.

    Returns ``(guide, nx, ny)``: ``guide[i] = (cost-to-go, anchor x, y, z)`` in cells for
    block ``i = bx + by * nx + bz * nx * ny``.  Kept with the query (per block size), so
    the runs of one query share it.
    """
    block = int(block)
    return problem.derived(("coarse_guide", block), lambda: _build(problem, block))


def coarse_blocked(space: Space, b: int) -> np.ndarray:
    """Blocks of ``b``³ cells that hold no free cell, kept with the space (every query on
    the map shares them)."""
    def build():
        occ = space.grid.occupancy
        shape = np.asarray(occ.shape)
        n = -(-shape // b)
        padded = np.ones(tuple(n * b), bool)
        padded[:shape[0], :shape[1], :shape[2]] = occ
        return padded.reshape(n[0], b, n[1], b, n[2], b).all(axis=(1, 3, 5))
    return space.derived(("coarse_blocked", b), build)


def _build(problem: Problem, b: int):
    shape = np.asarray(problem.grid.shape)
    n = -(-shape // b)
    blocked = coarse_blocked(problem.space, b)
    cs = problem.grid.cell_size
    start = tuple(int(c) // b for c in problem.start)
    goal = tuple(int(c) // b for c in problem.goal)
    coarse = Problem(VoxelGrid(blocked, cell_size=cs * b), start, goal, cost=problem.cost,
                     corner="loose")
    dist = _kernels.bounded_cost_to_go(coarse.tables, SLACK_FACTOR, SLACK_BLOCKS * cs * b)
    # unpad the coarse field (x fastest), to cells of the fine grid
    px, pxy = coarse.tables.px, coarse.tables.pxy
    ix, iy, iz = np.meshgrid(np.arange(n[0]), np.arange(n[1]), np.arange(n[2]),
                             indexing="ij")
    flat = (ix + 1) + (iy + 1) * px + (iz + 1) * pxy
    ctg = dist[flat.ravel(order="F")] / cs
    ctg[~np.isfinite(ctg)] = _UNREACHABLE
    guide = np.empty((ctg.shape[0], 4))
    guide[:, 0] = ctg
    for axis, idx in enumerate((ix, iy, iz)):
        lo = idx.ravel(order="F") * b
        width = np.minimum(b, shape[axis] - lo)
        guide[:, 1 + axis] = lo + (width - 1) / 2.0
    g = goal[0] + goal[1] * n[0] + goal[2] * n[0] * n[1]
    guide[g, 1:] = problem.goal
    guide[g, 0] = 0.0
    return guide, int(n[0]), int(n[1])


def coarse_route_path(problem: Problem, block: int, radius: int):
    """The exact optimum inside the tube of cells within ``radius`` (Chebyshev) of the coarse
    route -- steepest descent of the coarse cost-to-go from the start's block -- or ``None``
    when the tube holds no path.  Returns ``(flat cells, cost)``."""
    guide, nx, ny = coarse_guide(problem, block)
    nz = guide.shape[0] // (nx * ny)
    ctg = guide[:, 0]
    b = block
    here = tuple(int(c) // b for c in problem.start)
    goal = tuple(int(c) // b for c in problem.goal)
    anchors = [problem.start]
    for _ in range(guide.shape[0]):
        if here == goal:
            break
        i = here[0] + here[1] * nx + here[2] * nx * ny
        best, best_cost = None, ctg[i]
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    x, y, z = here[0] + dx, here[1] + dy, here[2] + dz
                    if 0 <= x < nx and 0 <= y < ny and 0 <= z < nz:
                        c = ctg[x + y * nx + z * nx * ny]
                        if c < best_cost:
                            best, best_cost = (x, y, z), c
        if best is None or best_cost >= _UNREACHABLE:
            return None
        here = best
        anchors.append(tuple(int(round(v)) for v in
                             guide[here[0] + here[1] * nx + here[2] * nx * ny, 1:]))
    anchors.append(problem.goal)
    path = problem.to_flat(np.asarray(anchors, np.int64))
    cells, w = _kernels.corridor_search(
        problem.tables, np.asarray(problem.grid.shape, np.int64), path, int(radius),
        *problem.space.bound_terms)
    if cells.shape[0] == 0:
        return None
    return cells, float(w)

