"""Exact searches: A* / Dijkstra from a start to a goal, and the reverse cost-to-go field."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import _MOVES, _coords, _legal, _lower_bound
from .heap import _grow, _sift_down, _sift_up

_INF = np.inf
_NO_LIMIT = np.iinfo(np.int64).max


# The search loops run in functions compiled without numba's reference counting
# (``_nrt=False``): numba counts references, atomically, on every array an inlined helper
# (the heap's sifts, the corner rule) receives, at every expansion, and in this loop those
# counts cost more than the search (docs/benchmarks.md: the exact planners and the tour's
# leg matrix, before and after).  Such a function cannot allocate, so it stops when the heap
# (or the list of touched cells) might overflow in the next expansion; its caller grows the
# arrays and calls it again.  The searches are the same, step for step.

@njit(cache=True, inline="always")
def _room(hf, hg, hn, touched, size, n_touched):
    """The heap (``size`` entries) and the list of touched cells (``n_touched``) grown, if
    need be, to hold one more expansion's 26 pushes: what a search loop compiled without
    reference counting stops for (see above)."""
    if size + 26 > hf.shape[0]:
        hf, hg, hn = _grow(hf, size), _grow(hg, size), _grow(hn, size)
    if n_touched + 26 > touched.shape[0]:
        touched = _grow(touched, n_touched)
    return hf, hg, hn, touched


@njit(cache=True, inline="always")
def _untouch(state, touched, n_touched):
    """Leave the caller's ``state`` all zero again: reset the cells a search touched."""
    for i in range(n_touched):
        state[touched[i]] = 0


@njit(cache=True, inline="always")
def _index_of(sorted_cells, u):
    """The index of ``u`` in the sorted array ``sorted_cells``, or -1 (a binary search)."""
    lo, hi = 0, sorted_cells.shape[0]
    while lo < hi:
        mid = (lo + hi) >> 1
        if sorted_cells[mid] < u:
            lo = mid + 1
        else:
            hi = mid
    return lo if lo < sorted_cells.shape[0] and sorted_cells[lo] == u else -1


@njit(cache=True, nogil=True, _nrt=False)
def _search_steps(tables, bound, use_heuristic, targets, work, counters):
    """The loop of :func:`_search`: settle cells in order of ``g`` (+ the lower bound to
    ``tables.goal`` with ``use_heuristic``) until every cell of ``targets`` is settled, the
    heap is empty, the heap or ``touched`` may overflow in the next expansion, or
    ``expanded`` reaches its limit (so a caller in Python can look at the clock or a
    cancellation between two slices of one search: :func:`search_slice`).

    ``bound`` is the cost model as the lower bound takes it, ``(cell_size, climb_weight,
    climb_abs)``; ``work`` the search's arrays, ``(state, g, parent, out, hf, hg, hn,
    touched)``: the workspace (``state``, ``g``, and ``parent``, which when not empty records
    each cell's predecessor), the targets' costs as they settle (``out``), the heap and the
    cells touched.  ``counters`` = (heap size, cells touched, targets remaining, expanded,
    expansion limit), read and written back."""
    (blocked, px, pxy, _, goal, move_offsets, check_offsets, check_counts,
     move_costs) = tables
    cell_size, climb_weight, climb_abs = bound
    state, g, parent, out, hf, hg, hn, touched = work
    size, n_touched, remaining, expanded = counters[0], counters[1], counters[2], counters[3]
    limit = counters[4]
    record = parent.shape[0] > 0
    gx, gy, gz = _coords(goal, px, pxy)
    ux = uy = uz = 0
    while size > 0 and remaining > 0:
        if size + 26 > hf.shape[0] or n_touched + 26 > touched.shape[0] or expanded >= limit:
            break
        u, gu = hn[0], hg[0]
        size -= 1
        hf[0], hg[0], hn[0] = hf[size], hg[size], hn[size]
        _sift_down(hf, hg, hn, size)
        if state[u] == 2:
            continue
        state[u] = 2
        expanded += 1
        t = _index_of(targets, u)
        if t >= 0:
            out[t] = gu
            remaining -= 1
            if remaining == 0:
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
                    touched[n_touched] = v
                    n_touched += 1
                state[v] = 1
                g[v] = gv
                if record:
                    parent[v] = u
                f = gv
                if use_heuristic:
                    vx = ux + _MOVES[d, 0]
                    vy = uy + _MOVES[d, 1]
                    vz = uz + _MOVES[d, 2]
                    f += _lower_bound(vx - gx, vy - gy, vz - gz, gz - vz, cell_size,
                                      climb_weight, climb_abs)
                hf[size], hg[size], hn[size] = f, gv, v
                _sift_up(hf, hg, hn, size)
                size += 1
    counters[0], counters[1], counters[2], counters[3] = size, n_touched, remaining, expanded


@njit(cache=True, inline="always")
def _search(tables, cell_size, climb_weight, climb_abs, use_heuristic, targets, state, g,
            parent):
    """A best-first search from ``tables.start`` until every cell of ``targets`` (sorted,
    unique) is settled: the shared body of A*/Dijkstra (one target, the goal) and of the
    leg matrix's multi-target Dijkstra.  Returns ``(costs of the targets, expanded)``,
    ``inf`` for a target not reached; ``state`` is left all zero."""
    px, pxy, start, goal = tables.px, tables.pxy, tables.start, tables.goal
    out = np.full(targets.shape[0], _INF)
    touched = np.empty(1024, np.int64)
    hf = np.empty(1024, np.float64)
    hg = np.empty(1024, np.float64)
    hn = np.empty(1024, np.int64)
    g[start] = 0.0
    if parent.shape[0] > 0:
        parent[start] = -1
    state[start] = 1
    touched[0] = start
    h0 = 0.0
    if use_heuristic:
        gx, gy, gz = _coords(goal, px, pxy)
        sx, sy, sz = _coords(start, px, pxy)
        h0 = _lower_bound(sx - gx, sy - gy, sz - gz, gz - sz, cell_size, climb_weight,
                          climb_abs)
    hf[0], hg[0], hn[0] = h0, 0.0, start
    counters = np.array([1, 1, targets.shape[0], 0, _NO_LIMIT], np.int64)
    while True:
        _search_steps(tables, (cell_size, climb_weight, climb_abs), use_heuristic, targets,
                      (state, g, parent, out, hf, hg, hn, touched), counters)
        if counters[0] == 0 or counters[2] == 0:
            break
        hf, hg, hn, touched = _room(hf, hg, hn, touched, counters[0], counters[1])
    _untouch(state, touched, counters[1])
    return out, counters[3]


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
    goal = tables.goal
    out, expanded = _search(tables, cell_size, climb_weight, climb_abs, use_heuristic,
                            np.array([goal], np.int64), state, g, parent)
    if out[0] == _INF:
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
    return path, out[0], expanded


@njit(cache=True, nogil=True)
def cost_to_go(tables):
    """Exact cost W from every cell to ``tables.goal`` (reverse Dijkstra); ``inf`` if
    unreachable.

    Legality is symmetric (the box of a move is the box of its reverse), but costs are not
    when climbing is weighted, so the edge relaxed for a predecessor ``u`` of ``v`` is the
    forward move ``u -> v``.
    """
    return reverse_dijkstra(tables, False, 0.0, 0.0)


@njit(cache=True, nogil=True, _nrt=False)
def _reverse_steps(tables, bounded, slack_factor, slack_add, dist, closed, hf, hg, hn,
                   counters, limits):
    """The loop of :func:`reverse_dijkstra`; ``counters`` = (heap size, done) and
    ``limits`` = (the bound on settled costs,), read and written back."""
    blocked, _, _, start, _, move_offsets, check_offsets, check_counts, move_costs = tables
    size, limit = counters[0], limits[0]
    while size > 0:
        if size + 26 > hf.shape[0]:
            break
        v, dv = hn[0], hg[0]
        if dv > limit:
            counters[1] = 1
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
                hf[size], hg[size], hn[size] = du, du, u
                _sift_up(hf, hg, hn, size)
                size += 1
    counters[0], limits[0] = size, limit


@njit(cache=True, nogil=True)
def reverse_dijkstra(tables, bounded, slack_factor, slack_add):
    """The reverse Dijkstra of :func:`cost_to_go`; with ``bounded`` it stops once the costs
    it settles pass ``slack_factor * W(start) + slack_add`` (cells beyond keep their
    tentative cost, an upper bound, or ``inf``)."""
    n = tables.blocked.shape[0]
    goal = tables.goal
    dist = np.full(n, _INF)
    closed = np.zeros(n, np.uint8)
    hf = np.empty(1024, np.float64)
    hg = np.empty(1024, np.float64)
    hn = np.empty(1024, np.int64)
    dist[goal] = 0.0
    hf[0], hg[0], hn[0] = 0.0, 0.0, goal
    counters = np.array([1, 0], np.int64)
    limits = np.array([_INF])
    while True:
        _reverse_steps(tables, bounded, slack_factor, slack_add, dist, closed, hf, hg, hn,
                       counters, limits)
        size = counters[0]
        if size == 0 or counters[1]:
            break
        hf, hg, hn = _grow(hf, size), _grow(hg, size), _grow(hn, size)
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
    return _search(tables, 0.0, 0.0, False, False, targets, state, g,
                   np.empty(0, np.int64))
