"""The colony's local search (beyond the paper): an exact A* restricted to a corridor of cells
around a path, run where the colony runs, so a local search costs no trip to Python."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import _MOVES, Tables
from .search import best_first_search


@njit(cache=True)
def _decoded(offset, px, pxy):
    """The move (dx, dy, dz), each in -1..1, of a flat ``offset`` in strides ``px``/``pxy``."""
    for dz in range(-1, 2):
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if dx + dy * px + dz * pxy == offset:
                    return dx, dy, dz
    return 0, 0, 0


@njit(cache=True)
def corridor_search(tables, shape, path, radius, cell_size, climb_weight, climb_abs):
    """Exact optimum (A*) among the cells within ``radius`` (Chebyshev) of ``path``.

    ``path`` holds flat cells of the padded layout of ``tables`` from start to goal, and
    ``shape`` is the grid's unpadded shape.  The corridor is cut out of the box around the
    path, padded with a blocked border, and searched as a map of its own -- the same optimum
    as the plain twin in ``tests/test_corridor.py`` (the corridor cut out as a grid and
    solved by :class:`antpath.AStar`).  Memory follows the box, not the map.

    Returns ``(cells, cost)``: the optimum's flat cells in the layout of ``tables`` (empty if
    none is found) and its cost W.
    """
    px, pxy = tables.px, tables.pxy
    n = path.shape[0]
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    rel = np.empty((n, 3), np.int64)
    for i in range(n):
        p = path[i]
        rel[i, 0] = p % px - 1
        rel[i, 1] = (p // px) % (pxy // px) - 1
        rel[i, 2] = p // pxy - 1
    for a in range(3):
        lo[a] = max(rel[:, a].min() - radius, 0)
        hi[a] = min(rel[:, a].max() + radius + 1, shape[a])
    bx, by, bz = hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]
    qx, qxy = bx + 2, (bx + 2) * (by + 2)
    blocked = np.ones(qxy * (bz + 2), np.uint8)
    for i in range(n):
        cx, cy, cz = rel[i, 0] - lo[0], rel[i, 1] - lo[1], rel[i, 2] - lo[2]
        for z in range(max(cz - radius, 0), min(cz + radius + 1, bz)):
            for y in range(max(cy - radius, 0), min(cy + radius + 1, by)):
                for x in range(max(cx - radius, 0), min(cx + radius + 1, bx)):
                    full = (x + lo[0] + 1) + (y + lo[1] + 1) * px + (z + lo[2] + 1) * pxy
                    blocked[(x + 1) + (y + 1) * qx + (z + 1) * qxy] = tables.blocked[full]
    moves = np.empty(26, np.int64)
    for d in range(26):
        moves[d] = _MOVES[d, 0] + _MOVES[d, 1] * qx + _MOVES[d, 2] * qxy
    checks = np.zeros_like(tables.check_offsets)
    for d in range(26):
        for c in range(tables.check_counts[d]):
            dx, dy, dz = _decoded(tables.check_offsets[d, c], px, pxy)
            checks[d, c] = dx + dy * qx + dz * qxy
    ends = np.empty(2, np.int64)
    for e, i in enumerate((0, n - 1)):
        ends[e] = (rel[i, 0] - lo[0] + 1) + (rel[i, 1] - lo[1] + 1) * qx \
            + (rel[i, 2] - lo[2] + 1) * qxy
    box = Tables(blocked, qx, qxy, ends[0], ends[1], moves, checks, tables.check_counts,
                 tables.move_costs)
    size = blocked.shape[0]
    found, cost, _ = best_first_search(box, cell_size, climb_weight, climb_abs, True,
                                       np.zeros(size, np.uint8), np.empty(size, np.float64),
                                       np.empty(size, np.int64))
    out = np.empty(found.shape[0], np.int64)
    for i in range(found.shape[0]):
        q = found[i]
        x, y, z = q % qx + lo[0], (q // qx) % (by + 2) + lo[1], q // qxy + lo[2]
        out[i] = x + y * px + z * pxy
    return out, cost
