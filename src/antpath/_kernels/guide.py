"""The ``guided`` colony's coarse field: a reverse Dijkstra on the coarsened grid that stops
once it has settled a margin beyond the start."""

from __future__ import annotations

import numpy as np
from numba import njit

from .pheromone import ensure_row
from .search import reverse_dijkstra


@njit(cache=True, nogil=True)
def bounded_cost_to_go(tables, slack_factor, slack_add):
    """Cost W from cells to ``tables.goal`` (reverse Dijkstra, as
    :func:`~.search.cost_to_go`), settled up to ``slack_factor * W(start) + slack_add``.

    Cells beyond that bound keep their tentative cost (an upper bound) or ``inf``: the
    colony only needs the field around the routes that can compete with the best one, and
    on a short query this settles a small part of the map.
    """
    return reverse_dijkstra(tables, True, slack_factor, slack_add)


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
