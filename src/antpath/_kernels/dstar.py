"""D* Lite (Koenig & Likhachev, "Fast Replanning for Navigation in Unknown Terrain", IEEE
T-RO 2005, the optimised version of its Fig. 5 with the key modifier ``km``) on the 26-move
graph of :mod:`.grid`.

The search runs from the goal: ``g(s)`` and ``rhs(s)`` estimate the cost W from ``s`` *to*
the goal, ``rhs(s) = min over successors s' of c(s, s') + g(s')`` with the forward move's
cost (climbing makes ``c(s, s')`` and ``c(s', s)`` differ), and a change of the map
touches only the cells whose outgoing moves changed.  Keys are ``(min(g, rhs) + h(start, s)
+ km, min(g, rhs))`` with ``h`` the consistent lower bound the forward A* uses
(:func:`.grid._lower_bound`), taken from the start to ``s``: octile distance plus k times
the climb from the start up to ``s``.  It is a metric-like bound (octile distance obeys the
triangle inequality, and so does ``max(dz, 0)`` and ``|dz|``), which is what both the
consistency of the keys and the ``km`` shift after a move of the start need.

Every array lives in one :data:`DStar` tuple that the caller keeps between calls:

``g``, ``rhs``   float64 per flat cell, read only where ``seen``;
``seen``         uint8 per flat cell: 0 means g = rhs = inf (so large maps touch only the
                 memory of the cells the searches reach);
``pos``          int64 per flat cell: 1 + the cell's index in the heap, 0 if not queued;
``hk1``, ``hk2``, ``hn``  the indexed binary min-heap (keys and cells), grown by doubling;
``ints``         [heap size, start, last start, goal, expanded, changes done];
``floats``       [km, cell size, climb weight, climb is abs (0/1)].

The loops run compiled without reference counting (``_nrt=False``, see :mod:`.search`):
they stop when the heap might overflow, and their callers grow it and call them again.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .grid import _coords, _legal, _lower_bound

DStar = namedtuple("DStar", "g rhs seen pos hk1 hk2 hn ints floats")

_INF = np.inf
_SIZE, _START, _LAST, _GOAL, _EXPANDED, _DONE = 0, 1, 2, 3, 4, 5
_TIE = 1e-10  # see _compute_steps
_ROOM = 28  # most heap entries one expansion (or one changed cell) can add


def new_dstar(n_cells: int, start: int, goal: int, cell_size: float, climb_weight: float,
              climb_abs: bool, capacity: int = 1024) -> DStar:
    """A fresh state for a search towards ``goal`` from ``start`` (flat cells), ready for
    :func:`dstar_init`.  ``seen`` and ``pos`` are zeroed lazily by the OS, ``g`` and
    ``rhs`` are never read before they are written: nothing here is O(cells) in memory
    touched."""
    return DStar(np.empty(n_cells, np.float64), np.empty(n_cells, np.float64),
                 np.zeros(n_cells, np.uint8), np.zeros(n_cells, np.int64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.float64),
                 np.empty(capacity, np.int64),
                 np.array([0, start, start, goal, 0, 0], np.int64),
                 np.array([0.0, cell_size, climb_weight, 1.0 if climb_abs else 0.0]))


def grow_heap(st: DStar) -> DStar:
    """The state with its heap arrays twice as long (the caller keeps the new tuple)."""
    size = int(st.ints[_SIZE])
    out = []
    for a in (st.hk1, st.hk2, st.hn):
        b = np.empty(2 * a.shape[0], a.dtype)
        b[:size] = a[:size]
        out.append(b)
    return st._replace(hk1=out[0], hk2=out[1], hn=out[2])


# ------------------------------------------------------------------------- values, keys
@njit(cache=True, inline="always")
def _g(st, s):
    return st.g[s] if st.seen[s] else _INF


@njit(cache=True, inline="always")
def _rhs(st, s):
    return st.rhs[s] if st.seen[s] else _INF


@njit(cache=True, inline="always")
def _touch(st, s):
    if not st.seen[s]:
        st.seen[s] = 1
        st.g[s] = _INF
        st.rhs[s] = _INF


@njit(cache=True, inline="always")
def _h(st, px, pxy, a, b):
    """The lower bound on W from flat cell ``a`` to flat cell ``b``."""
    ax, ay, az = _coords(a, px, pxy)
    bx, by, bz = _coords(b, px, pxy)
    return _lower_bound(bx - ax, by - ay, bz - az, bz - az, st.floats[1], st.floats[2],
                        st.floats[3] != 0.0)


@njit(cache=True, inline="always")
def _key1(st, px, pxy, s):
    m = min(_g(st, s), _rhs(st, s))
    return m + _h(st, px, pxy, st.ints[_START], s) + st.floats[0]


# ------------------------------------------------------------------ indexed binary heap
@njit(cache=True, inline="always")
def _less(st, i, j):
    return st.hk1[i] < st.hk1[j] or (st.hk1[i] == st.hk1[j] and st.hk2[i] < st.hk2[j])


@njit(cache=True, inline="always")
def _swap(st, i, j):
    st.hk1[i], st.hk1[j] = st.hk1[j], st.hk1[i]
    st.hk2[i], st.hk2[j] = st.hk2[j], st.hk2[i]
    st.hn[i], st.hn[j] = st.hn[j], st.hn[i]
    st.pos[st.hn[i]] = i + 1
    st.pos[st.hn[j]] = j + 1


@njit(cache=True, inline="always")
def _up(st, i):
    while i > 0:
        parent = (i - 1) >> 1
        if _less(st, i, parent):
            _swap(st, i, parent)
            i = parent
        else:
            break


@njit(cache=True, inline="always")
def _down(st, i):
    size = st.ints[_SIZE]
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        if left + 1 < size and _less(st, left + 1, left):
            best = left + 1
        if _less(st, best, i):
            _swap(st, i, best)
            i = best
        else:
            break


@njit(cache=True, inline="always")
def _set_key(st, s, k1, k2):
    """Insert ``s`` with key (k1, k2), or move it to that key if it is queued."""
    i = st.pos[s] - 1
    if i < 0:
        i = st.ints[_SIZE]
        st.ints[_SIZE] = i + 1
        st.hn[i] = s
        st.pos[s] = i + 1
        st.hk1[i], st.hk2[i] = k1, k2
        _up(st, i)
        return
    old1, old2 = st.hk1[i], st.hk2[i]
    st.hk1[i], st.hk2[i] = k1, k2
    if k1 < old1 or (k1 == old1 and k2 < old2):
        _up(st, i)
    else:
        _down(st, i)


@njit(cache=True, inline="always")
def _remove(st, s):
    i = st.pos[s] - 1
    if i < 0:
        return
    last = st.ints[_SIZE] - 1
    st.ints[_SIZE] = last
    st.pos[s] = 0
    if i == last:
        return
    st.hk1[i], st.hk2[i], st.hn[i] = st.hk1[last], st.hk2[last], st.hn[last]
    st.pos[st.hn[i]] = i + 1
    _up(st, i)
    _down(st, st.pos[st.hn[i]] - 1)


# ------------------------------------------------------------------------ D* Lite steps
@njit(cache=True, inline="always")
def _best_successor_cost(tables, st, u):
    """rhs(u) from its definition: min over legal moves u -> v of c(u, v) + g(v)."""
    blocked, move_offsets = tables.blocked, tables.move_offsets
    best = _INF
    if blocked[u]:
        return best
    for d in range(26):
        v = u + move_offsets[d]
        if blocked[v] or not st.seen[v]:
            continue
        gv = st.g[v]
        if gv == _INF or not _legal(blocked, u, d, tables.check_offsets, tables.check_counts):
            continue
        c = tables.move_costs[d] + gv
        if c < best:
            best = c
    return best


@njit(cache=True, inline="always")
def _update_vertex(tables, st, u):
    gu, ru = _g(st, u), _rhs(st, u)
    if gu != ru:
        _set_key(st, u, _key1(st, tables.px, tables.pxy, u), min(gu, ru))
    elif st.pos[u]:
        _remove(st, u)


@njit(cache=True, nogil=True, _nrt=False)
def _compute_steps(tables, st, limit):
    """ComputeShortestPath until the start is consistent and no queued key is below its
    key, the heap might overflow in the next expansion, or ``limit`` expansions were made
    (``ints[4]`` counts them).  Returns 1 when done, 0 when it stopped early."""
    blocked, px, pxy = tables.blocked, tables.px, tables.pxy
    move_offsets, move_costs = tables.move_offsets, tables.move_costs
    goal = st.ints[_GOAL]
    while st.ints[_SIZE] > 0:
        if st.ints[_SIZE] + _ROOM > st.hk1.shape[0] or st.ints[_EXPANDED] >= limit:
            return 0
        start = st.ints[_START]
        u = st.hn[0]
        k1, k2 = st.hk1[0], st.hk2[0]
        gs, rs = _g(st, start), _rhs(st, start)
        s1 = min(gs, rs) + st.floats[0]  # h(start, start) = 0
        # Fig. 5 stops once TopKey() >= key(start); rounding makes the keys of cells on an
        # optimal path differ from the start's in the last bits (their exact values tie),
        # and a cell left queued a hair above the start's key breaks the trace.  So every
        # cell whose first key is within a relative 1e-10 of the start's is expanded too:
        # in exact arithmetic only the start ties that closely with a smaller second key.
        if k1 > s1 + _TIE * max(1.0, abs(s1)) and rs <= gs:
            return 1
        gu, ru = _g(st, u), _rhs(st, u)
        n1, n2 = _key1(st, px, pxy, u), min(gu, ru)
        if k1 < n1 or (k1 == n1 and k2 < n2):
            _set_key(st, u, n1, n2)
            continue
        st.ints[_EXPANDED] += 1
        if gu > ru:  # overconsistent: settle g, lower the rhs of the predecessors
            st.g[u] = ru
            _remove(st, u)
            for d in range(26):
                s = u - move_offsets[d]  # s reaches u by move d
                if blocked[s] or s == goal:
                    continue
                if not _legal(blocked, s, d, tables.check_offsets, tables.check_counts):
                    continue
                _touch(st, s)
                c = move_costs[d] + ru
                if c < st.rhs[s]:
                    st.rhs[s] = c
                _update_vertex(tables, st, s)
        else:  # underconsistent: raise g to inf, recompute who relied on it
            st.g[u] = _INF
            for d in range(26):
                s = u - move_offsets[d]
                if blocked[s] or not st.seen[s] or s == goal:
                    continue
                if not _legal(blocked, s, d, tables.check_offsets, tables.check_counts):
                    continue
                if st.rhs[s] == move_costs[d] + gu:
                    st.rhs[s] = _best_successor_cost(tables, st, s)
                _update_vertex(tables, st, s)
            _update_vertex(tables, st, u)  # rhs(u) does not depend on g(u): no self-moves
    return 1


@njit(cache=True, nogil=True, _nrt=False)
def _changed_steps(tables, st, cells):
    """The cells whose moves may have changed cost after ``cells`` changed state: each
    changed cell and its 26 neighbours (the box of any move that touches a cell lies within
    one cell of the move's source).  Their rhs is recomputed from its definition.  Resumes
    at ``ints[5]``; returns 1 when all cells are done."""
    goal = st.ints[_GOAL]
    while st.ints[_DONE] < cells.shape[0]:
        if st.ints[_SIZE] + 27 * _ROOM > st.hk1.shape[0]:
            return 0
        c = cells[st.ints[_DONE]]
        for d in range(27):
            u = c if d == 26 else c + tables.move_offsets[d]
            # an unseen free cell may have gained a move to a cell with a finite g (a box
            # that opened), so only an unseen *blocked* cell is known to stay at inf
            if u == goal or (tables.blocked[u] and not st.seen[u]):
                continue
            _touch(st, u)
            st.rhs[u] = _best_successor_cost(tables, st, u)
            _update_vertex(tables, st, u)
        st.ints[_DONE] += 1
    return 1


@njit(cache=True)
def dstar_init(tables, st):
    """Queue the goal (rhs = 0): the state of Fig. 5's Initialize()."""
    goal = st.ints[_GOAL]
    _touch(st, goal)
    st.rhs[goal] = 0.0
    _update_vertex(tables, st, goal)


@njit(cache=True)
def dstar_move_start(tables, st, start):
    """The UAV is now at ``start``: ``km += h(last, start)``, as Fig. 5 does before it
    applies the changes that the move revealed (done at every move, which keeps the queued
    keys lower bounds whether or not the map changed)."""
    last = st.ints[_LAST]
    st.floats[0] += _h(st, tables.px, tables.pxy, last, start)
    st.ints[_LAST] = start
    st.ints[_START] = start


def dstar_replan(tables, st: DStar, changed: np.ndarray, limit: int = np.iinfo(np.int64).max):
    """Apply the changed flat cells ``changed`` (``tables.blocked`` already updated), then
    ComputeShortestPath.  Returns ``(state, done)``; ``st.ints[4]`` holds this call's
    expansions.  Heaps grow here, in Python, between slices."""
    st.ints[_DONE] = 0
    st.ints[_EXPANDED] = 0
    while not _changed_steps(tables, st, changed):
        st = grow_heap(st)
    while True:
        if _compute_steps(tables, st, limit):
            return st, True
        if st.ints[_EXPANDED] >= limit:
            return st, False
        st = grow_heap(st)


@njit(cache=True)
def dstar_path(tables, st):
    """The plan from the start: follow the successor minimising c(s, s') + g(s') (Fig. 5),
    summing the moves' costs from the start as A* does.  Returns ``(flat path, cost)``;
    an empty path and ``inf`` when ``rhs(start)`` is infinite or the trace stalls."""
    blocked, move_offsets, move_costs = tables.blocked, tables.move_offsets, tables.move_costs
    start, goal = st.ints[_START], st.ints[_GOAL]
    if _rhs(st, start) == _INF and start != goal:
        return np.empty(0, np.int64), _INF
    out = np.empty(64, np.int64)
    out[0] = start
    n = 1
    cost = 0.0
    u = start
    while u != goal:
        best, best_d = _INF, -1
        for d in range(26):
            v = u + move_offsets[d]
            if blocked[v] or not st.seen[v]:
                continue
            if not _legal(blocked, u, d, tables.check_offsets, tables.check_counts):
                continue
            c = move_costs[d] + st.g[v]
            if c < best:
                best, best_d = c, d
        if best_d < 0 or n > blocked.shape[0]:
            return np.empty(0, np.int64), _INF
        u = u + move_offsets[best_d]
        cost += move_costs[best_d]
        if n == out.shape[0]:
            grown = np.empty(2 * n, np.int64)
            grown[:n] = out
            out = grown
        out[n] = u
        n += 1
    return out[:n].copy(), cost


@njit(cache=True)
def dstar_cost(st):
    """rhs(start): the plan's cost W as the search knows it (inf: no path)."""
    start = st.ints[_START]
    return 0.0 if start == st.ints[_GOAL] else _rhs(st, start)
