"""Compiled hot loops (numba).  Private: pure functions over flat arrays.

Every function here works on the padded flat layout built by :class:`antpath.problem.Problem`:
``blocked[p]`` is 1 for occupied or outside cells, ``move_offsets[d]`` the flat step of move
``d``, ``check_offsets[d, :check_counts[d]]`` the flat offsets (from the source) of the cells
that move ``d`` needs free under the corner rule, ``move_costs[d]`` its cost W.

No function here draws random numbers from a library RNG or touches Python objects; the
colony's randomness arrives as 64-bit seeds and is expanded by the small splitmix64 stream
below, so each ant's stream is fixed by its seed alone.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_INF = np.inf


# ============================================================ move legality
@njit(cache=True, inline="always")
def _legal(blocked, p, d, check_offsets, check_counts):
    for c in range(check_counts[d]):
        if blocked[p + check_offsets[d, c]]:
            return False
    return True


@njit(cache=True, inline="always")
def _coords(p, px, pxy):
    return p % px, (p // px) % (pxy // px), p // pxy


@njit(cache=True, inline="always")
def _lower_bound(p, goal, px, pxy, cell_size, climb_weight, climb_abs):
    x, y, z = _coords(p, px, pxy)
    gx, gy, gz = _coords(goal, px, pxy)
    a = abs(x - gx)
    b = abs(y - gy)
    c = abs(z - gz)
    # sort so that a >= b >= c
    if a < b:
        a, b = b, a
    if b < c:
        b, c = c, b
    if a < b:
        a, b = b, a
    octile = 1.7320508075688772 * c + 1.4142135623730951 * (b - c) + (a - b)
    dz = gz - z
    if climb_abs:
        climb = abs(dz)
    else:
        climb = dz if dz > 0 else 0
    return (octile + climb_weight * climb) * cell_size


# ============================================================ binary heap
# A lazy binary min-heap keyed on (f, -g): among equal f, deeper nodes come first,
# which on grids with many ties cuts A* expansions sharply without losing optimality.
@njit(cache=True, inline="always")
def _less(hf, hg, i, j):
    return hf[i] < hf[j] or (hf[i] == hf[j] and hg[i] > hg[j])


@njit(cache=True)
def _heap_push(hf, hg, hn, size, f, g, node):
    if size == hf.shape[0]:
        cap = hf.shape[0] * 2
        nf = np.empty(cap, np.float64)
        ng = np.empty(cap, np.float64)
        nn = np.empty(cap, np.int64)
        nf[:size] = hf[:size]
        ng[:size] = hg[:size]
        nn[:size] = hn[:size]
        hf, hg, hn = nf, ng, nn
    i = size
    hf[i] = f
    hg[i] = g
    hn[i] = node
    while i > 0:
        parent = (i - 1) >> 1
        if _less(hf, hg, i, parent):
            hf[i], hf[parent] = hf[parent], hf[i]
            hg[i], hg[parent] = hg[parent], hg[i]
            hn[i], hn[parent] = hn[parent], hn[i]
            i = parent
        else:
            break
    return hf, hg, hn, size + 1


@njit(cache=True)
def _heap_pop(hf, hg, hn, size):
    node = hn[0]
    g = hg[0]
    size -= 1
    hf[0] = hf[size]
    hg[0] = hg[size]
    hn[0] = hn[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        right = left + 1
        if right < size and _less(hf, hg, right, left):
            best = right
        if _less(hf, hg, best, i):
            hf[i], hf[best] = hf[best], hf[i]
            hg[i], hg[best] = hg[best], hg[i]
            hn[i], hn[best] = hn[best], hn[i]
            i = best
        else:
            break
    return node, g, size


# ============================================================ exact search
@njit(cache=True)
def best_first_search(blocked, px, pxy, start, goal, move_offsets, check_offsets,
                      check_counts, move_costs, cell_size, climb_weight, climb_abs,
                      use_heuristic):
    """A* (``use_heuristic``) or Dijkstra from ``start`` to ``goal``.

    Returns ``(path, cost, expanded)``: the flat cells of an optimal path (empty when the
    goal is unreachable), its cost W accumulated edge by edge along the path, and the
    number of expanded nodes.
    """
    n = blocked.shape[0]
    g = np.full(n, _INF)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.uint8)
    cap = 1024
    hf = np.empty(cap, np.float64)
    hg = np.empty(cap, np.float64)
    hn = np.empty(cap, np.int64)
    size = 0
    g[start] = 0.0
    h0 = 0.0
    if use_heuristic:
        h0 = _lower_bound(start, goal, px, pxy, cell_size, climb_weight, climb_abs)
    hf, hg, hn, size = _heap_push(hf, hg, hn, size, h0, 0.0, start)
    expanded = 0
    found = False
    while size > 0:
        u, gu, size = _heap_pop(hf, hg, hn, size)
        if closed[u]:
            continue
        closed[u] = 1
        expanded += 1
        if u == goal:
            found = True
            break
        for d in range(26):
            v = u + move_offsets[d]
            if blocked[v] or closed[v]:
                continue
            if not _legal(blocked, u, d, check_offsets, check_counts):
                continue
            gv = gu + move_costs[d]
            if gv < g[v]:
                g[v] = gv
                parent[v] = u
                f = gv
                if use_heuristic:
                    f += _lower_bound(v, goal, px, pxy, cell_size, climb_weight, climb_abs)
                hf, hg, hn, size = _heap_push(hf, hg, hn, size, f, gv, v)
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


@njit(cache=True)
def cost_to_go(blocked, goal, move_offsets, check_offsets, check_counts, move_costs):
    """Exact cost W from every cell to ``goal`` (reverse Dijkstra); ``inf`` if unreachable.

    Legality is symmetric (the box of a move is the box of its reverse), but costs are not
    when climbing is weighted, so the edge relaxed for a predecessor ``u`` of ``v`` is the
    forward move ``u -> v``.
    """
    n = blocked.shape[0]
    dist = np.full(n, _INF)
    closed = np.zeros(n, np.uint8)
    cap = 1024
    hf = np.empty(cap, np.float64)
    hg = np.empty(cap, np.float64)
    hn = np.empty(cap, np.int64)
    size = 0
    dist[goal] = 0.0
    hf, hg, hn, size = _heap_push(hf, hg, hn, size, 0.0, 0.0, goal)
    while size > 0:
        v, dv, size = _heap_pop(hf, hg, hn, size)
        if closed[v]:
            continue
        closed[v] = 1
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
                hf, hg, hn, size = _heap_push(hf, hg, hn, size, du, du, u)
    return dist


# ============================================================ randomness
@njit(cache=True, inline="always")
def _splitmix_next(state):
    """One step of splitmix64: returns (new_state, uniform in [0, 1))."""
    state = (state + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = state
    z = ((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) \
        & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) \
        & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = z ^ (z >> np.uint64(31))
    return state, (z >> np.uint64(11)) * (1.0 / 9007199254740992.0)
