"""Exact searches: A* / Dijkstra from a start to a goal, and the reverse cost-to-go field."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import _MOVES, _coords, _legal, _lower_bound
from .heap import _grow, _sift_down, _sift_up

_INF = np.inf


@njit(cache=True, nogil=True)  # nogil: Ctrl-C is honoured while it runs (cli main thread)
def best_first_search(tables, cell_size, climb_weight, climb_abs, use_heuristic, state, g,
                      parent):
    """A* (``use_heuristic``) or Dijkstra from ``tables.start`` to ``tables.goal``.

    ``state``, ``g`` and ``parent`` are the caller's workspace, as long as ``blocked``:
    ``state`` must be all zero (0 unseen, 1 open, 2 closed) and is left all zero again;
    ``g`` and ``parent`` are read only where ``state > 0``.  So a search touches memory in
    proportion to what it visits, and one workspace serves query after query.

    Returns ``(path, cost, expanded)``: the flat cells of an optimal path (empty when the
    goal is unreachable), its cost W accumulated edge by edge along the path, and the
    number of expanded nodes.
    """
    (blocked, px, pxy, start, goal, move_offsets, check_offsets, check_counts,
     move_costs) = tables
    touched = np.empty(1024, np.int64)
    cap = 1024
    hf = np.empty(cap, np.float64)
    hg = np.empty(cap, np.float64)
    hn = np.empty(cap, np.int64)
    g[start] = 0.0
    parent[start] = -1
    state[start] = 1
    touched[0] = start
    n_touched = 1
    gx, gy, gz = _coords(goal, px, pxy)
    ux = uy = uz = 0
    h0 = 0.0
    if use_heuristic:
        sx, sy, sz = _coords(start, px, pxy)
        h0 = _lower_bound(sx - gx, sy - gy, sz - gz, gz - sz, cell_size, climb_weight,
                          climb_abs)
    hf[0], hg[0], hn[0] = h0, 0.0, start
    size = 1
    expanded = 0
    found = False
    while size > 0:
        u, gu = hn[0], hg[0]
        size -= 1
        hf[0], hg[0], hn[0] = hf[size], hg[size], hn[size]
        _sift_down(hf, hg, hn, size)
        if state[u] == 2:
            continue
        state[u] = 2
        expanded += 1
        if u == goal:
            found = True
            break
        if use_heuristic:
            ux, uy, uz = _coords(u, px, pxy)
        for d in range(26):
            v = u + move_offsets[d]
            sv = state[v]
            if blocked[v] or sv == 2:
                continue
            if not _legal(blocked, u, d, check_offsets, check_counts):
                continue
            gv = gu + move_costs[d]
            if sv == 0 or gv < g[v]:
                if sv == 0:
                    if n_touched == touched.shape[0]:
                        touched = _grow(touched, n_touched)
                    touched[n_touched] = v
                    n_touched += 1
                state[v] = 1
                g[v] = gv
                parent[v] = u
                f = gv
                if use_heuristic:
                    vx = ux + _MOVES[d, 0]
                    vy = uy + _MOVES[d, 1]
                    vz = uz + _MOVES[d, 2]
                    f += _lower_bound(vx - gx, vy - gy, vz - gz, gz - vz, cell_size,
                                      climb_weight, climb_abs)
                if size == hf.shape[0]:
                    hf, hg, hn = _grow(hf, size), _grow(hg, size), _grow(hn, size)
                hf[size], hg[size], hn[size] = f, gv, v
                _sift_up(hf, hg, hn, size)
                size += 1
    for i in range(n_touched):
        state[touched[i]] = 0
    if not found:
        return np.empty(0, np.int64), _INF, expanded
    length = 0
    v = goal
    while v != -1:
        length += 1
        v = parent[v]
    path = np.empty(length, np.int64)
    v = goal
    for i in range(length - 1, -1, -1):
        path[i] = v
        v = parent[v]
    return path, g[goal], expanded


@njit(cache=True, nogil=True)
def cost_to_go(tables):
    """Exact cost W from every cell to ``tables.goal`` (reverse Dijkstra); ``inf`` if
    unreachable.

    Legality is symmetric (the box of a move is the box of its reverse), but costs are not
    when climbing is weighted, so the edge relaxed for a predecessor ``u`` of ``v`` is the
    forward move ``u -> v``.
    """
    return reverse_dijkstra(tables, False, 0.0, 0.0)


@njit(cache=True, nogil=True)
def reverse_dijkstra(tables, bounded, slack_factor, slack_add):
    """The reverse Dijkstra of :func:`cost_to_go`; with ``bounded`` it stops once the costs
    it settles pass ``slack_factor * W(start) + slack_add`` (cells beyond keep their
    tentative cost, an upper bound, or ``inf``)."""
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
        if bounded and v == start:
            limit = slack_factor * dv + slack_add
        for d in range(26):
            # u = v - offset[d] reaches v by move d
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


@njit(cache=True, nogil=True)
def dijkstra_to_targets(tables, targets, state, g):
    """Exact cost W from ``tables.start`` to each flat cell of ``targets`` (sorted, unique);
    ``inf`` for a target that cannot be reached.

    Dijkstra that stops once every target is settled, so one call per waypoint gives a row
    of the tour's leg matrix.  ``state`` (all zero, left all zero) and ``g`` are the caller's
    workspace as long as ``blocked``; the kernel releases the GIL, so threads each with their
    own workspace run rows side by side.  Returns ``(costs, expanded)``.
    """
    blocked, _, _, start, _, move_offsets, check_offsets, check_counts, move_costs = tables
    n_targets = targets.shape[0]
    out = np.full(n_targets, _INF)
    touched = np.empty(1024, np.int64)
    cap = 1024
    hf = np.empty(cap, np.float64)
    hg = np.empty(cap, np.float64)
    hn = np.empty(cap, np.int64)
    g[start] = 0.0
    state[start] = 1
    touched[0] = start
    n_touched = 1
    hf[0], hg[0], hn[0] = 0.0, 0.0, start
    size = 1
    expanded = 0
    remaining = n_targets
    while size > 0 and remaining > 0:
        u, gu = hn[0], hg[0]
        size -= 1
        hf[0], hg[0], hn[0] = hf[size], hg[size], hn[size]
        _sift_down(hf, hg, hn, size)
        if state[u] == 2:
            continue
        state[u] = 2
        expanded += 1
        t = np.searchsorted(targets, u)
        if t < n_targets and targets[t] == u:
            out[t] = gu
            remaining -= 1
        for d in range(26):
            v = u + move_offsets[d]
            sv = state[v]
            if blocked[v] or sv == 2:
                continue
            if not _legal(blocked, u, d, check_offsets, check_counts):
                continue
            gv = gu + move_costs[d]
            if sv == 0 or gv < g[v]:
                if sv == 0:
                    if n_touched == touched.shape[0]:
                        touched = _grow(touched, n_touched)
                    touched[n_touched] = v
                    n_touched += 1
                state[v] = 1
                g[v] = gv
                if size == hf.shape[0]:
                    hf, hg, hn = _grow(hf, size), _grow(hg, size), _grow(hn, size)
                hf[size], hg[size], hn[size] = gv, gv, v
                _sift_up(hf, hg, hn, size)
                size += 1
    for i in range(n_touched):
        state[touched[i]] = 0
    return out, expanded
