"""The ``guided`` colony's coarse field: a reverse Dijkstra on the coarsened grid that stops
once it has settled a margin beyond the start."""

from __future__ import annotations

import numpy as np
from numba import njit

from .colony import ensure_row
from .grid import _legal
from .heap import _grow, _sift_down, _sift_up

_INF = np.inf


@njit(cache=True, nogil=True)
def bounded_cost_to_go(tables, slack_factor, slack_add):
    """Cost W from cells to ``tables.goal`` (reverse Dijkstra, as
    :func:`~.search.cost_to_go`), settled up to ``slack_factor * W(start) + slack_add``.

    Cells beyond that bound keep their tentative cost (an upper bound) or ``inf``: the
    colony only needs the field around the routes that can compete with the best one, and
    on a short query this settles a small part of the map.
    """
    blocked, _, _, start, goal, move_offsets, check_offsets, check_counts, move_costs = tables
    n = blocked.shape[0]
    dist = np.full(n, _INF)
    closed = np.zeros(n, np.uint8)
    cap = 1024
    hf = np.empty(cap, np.float64)
    hg = np.empty(cap, np.float64)
    hn = np.empty(cap, np.int64)
    dist[goal] = 0.0
    hf[0], hg[0], hn[0] = 0.0, 0.0, goal
    size = 1
    limit = _INF
    while size > 0:
        v, dv = hn[0], hg[0]
        if dv > limit:
            break
        size -= 1
        hf[0], hg[0], hn[0] = hf[size], hg[size], hn[size]
        _sift_down(hf, hg, hn, size)
        if closed[v]:
            continue
        closed[v] = 1
        if v == start:
            limit = slack_factor * dv + slack_add
        for d in range(26):
            u = v - move_offsets[d]
            if blocked[u] or closed[u]:
                continue
            if not _legal(blocked, u, d, check_offsets, check_counts):
                continue
            du = dv + move_costs[d]
            if du < dist[u]:
                dist[u] = du
                if size == hf.shape[0]:
                    hf, hg, hn = _grow(hf, size), _grow(hg, size), _grow(hn, size)
                hf[size], hg[size], hn[size] = du, du, u
                _sift_up(hf, hg, hn, size)
                size += 1
    return dist


@njit(cache=True)
def seed_pheromone(pheromone, tables, cells, value):
    """Set the pheromone of every move along the path ``cells`` to ``value`` (rows created
    as needed); returns ``(pheromone, dirs)``, ``dirs`` the path's moves."""
    n = cells.shape[0]
    dirs = np.empty(max(n, 1), np.int64)
    for i in range(n - 1):
        step = cells[i + 1] - cells[i]
        for d in range(26):
            if tables.move_offsets[d] == step:
                dirs[i] = d
                break
        pheromone, r = ensure_row(pheromone, cells[i])
        pheromone.rows[r, dirs[i]] = value
    return pheromone, dirs
