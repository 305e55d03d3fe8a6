"""D* Lite (Koenig & Likhachev, "Fast Replanning for Navigation in Unknown Terrain", IEEE
T-RO 2005, the optimised version of its Fig. 5 with the key modifier ``km``) on the 26-move
graph of :mod:`.grid`, with the keys of Anytime D* at an infinitesimal inflation.

The search runs from the goal: ``g(s)`` and ``rhs(s)`` estimate the cost W from ``s`` *to*
the goal, ``rhs(s) = min over successors s' of c(s, s') + g(s')`` with the forward move's
cost (climbing makes ``c(s, s')`` and ``c(s', s)`` differ), and a change of the map
touches only the cells whose outgoing moves changed.  ``h`` is the consistent lower bound
the forward A* uses (octile distance plus k times the climb), taken from the start to
``s``; it obeys the triangle inequality, which the ``km`` shift after a move needs.

**Exact integers.**  The search counts W in quanta of ``2**-bits`` cells: each move's
length (1, √2, √3) and the climb weight are rounded to a whole number of quanta once
(:func:`quantized_costs`), and every g, rhs, h, km and key is then a sum of integers held
exactly in a float64 (below :data:`EXACT_LIMIT`; :func:`dstar_replan` reports the largest
key so the caller can rebuild at a coarser quantum if a map ever needs it).  So ties are
ties: there is no rounding tolerance in the stopping rule.  The plan is the optimum of the
quantized costs; its true cost (summed from the true move costs) differs from the true
optimum by at most ``n 2**-bits`` cells for plans of ``n`` moves, and not at all unless two
paths' true costs differ by less than that (on the test maps: never, to 1e-9).

**Keys and ties.**  Fig. 5's key ``(m + H, m)`` (``m = min(g, rhs)``, ``H = h(start, s) +
km``) breaks ties of the first key towards the goal, so on open maps, where the bound is
nearly exact, it expands every cell of the region of tied optimal paths (35,363 cells on
five Moving AI Complex flights against repeated A*'s 5,330).  The key here is Anytime D*'s
(Likhachev, Ferguson, Gordon, Stentz & Thrun, ICAPS 2005): ``[m + ε H; m]`` for an
overconsistent cell (g > rhs), ``[g + H; g]`` otherwise, whose plans cost at most ε times
the optimum.  Taking ε = 1 + δ with δ smaller than any gap between distinct integer keys
divided by the largest H, the order is that of ``(m + H, H, m)`` for an overconsistent
cell and ``(m + H, 0, m)`` otherwise -- ties go to the cell nearest the start, as A* breaks
them towards the deeper cell, and underconsistent cells come before overconsistent ones --
and the bound ε g* with integer costs leaves only g* itself.  Its stopping rule: the start
consistent and no queued key below the start's key.

Every array lives in one :data:`DStar` tuple that the caller keeps between calls:

``g``, ``rhs``   float64 per flat cell, read only where ``seen``;
``seen``         uint8 per flat cell: 0 means g = rhs = inf (so large maps touch only the
                 memory of the cells the searches reach);
``pos``          int64 per flat cell: 1 + the cell's index in the heap, 0 if not queued;
``hk1``, ``hk2``, ``hk3``, ``hn``  the indexed binary min-heap (keys and cells), grown by
                 doubling;
``qcost``        the 26 moves' quantized costs;
``ints``         [heap size, start, last start, goal, expanded, changes done];
``floats``       [km, q1, q2, q3, kq, climb is abs (0/1), largest finite key queued].

The loops run compiled without reference counting (``_nrt=False``, see :mod:`.search`):
they stop when the heap might overflow, and their callers grow it and call them again.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .grid import _coords, _legal

DStar = namedtuple("DStar", "g rhs seen pos hk1 hk2 hk3 hn qcost ints floats")

_INF = np.inf
_SIZE, _START, _LAST, _GOAL, _EXPANDED, _DONE = 0, 1, 2, 3, 4, 5
_KM, _Q1, _Q2, _Q3, _KQ, _ABS, _MAXK = 0, 1, 2, 3, 4, 5, 6
_ROOM = 28  # most heap entries one expansion (or one changed cell) can add
#: the largest value the search may reach and stay exact (integers in a float64)
EXACT_LIMIT = float(2 ** 52)


def precision_bits(shape, climb_weight: float) -> int:
    """The bits ``p`` of the quantum ``2**-p`` cells: 40 on small maps, fewer on large ones,
    so that a path of 16 map diameters and a km as large stay below 2**50."""
    span = 16.0 * float(sum(shape)) * (1.7320508075688772 + abs(climb_weight)) + 1.0
    return int(min(40, 50 - int(np.ceil(np.log2(span)))))


def quantized_costs(moves: np.ndarray, climb_weight: float, climb_abs: bool, bits: int):
    """The search's move costs and bound terms as integers (in float64) of ``2**-bits``
    cells: ``(qcost per move, [q1, q2, q3, kq])`` with ``q_n`` the length of a move along
    ``n`` axes and ``kq`` the climb weight."""
    unit = float(2 ** bits)
    q = np.array([0.0, round(unit), round(np.sqrt(2.0) * unit), round(np.sqrt(3.0) * unit)])
    kq = float(round(climb_weight * unit))
    axes = np.abs(moves).sum(axis=1)
    dz = moves[:, 2]
    climb = np.abs(dz) if climb_abs else np.maximum(dz, 0)
    return q[axes] + kq * climb, np.array([q[1], q[2], q[3], kq])


def new_dstar(n_cells: int, start: int, goal: int, moves: np.ndarray, climb_weight: float,
              climb_abs: bool, bits: int, capacity: int = 1024) -> DStar:
    """A fresh state for a search towards ``goal`` from ``start`` (flat cells), ready for
    :func:`dstar_init`; ``moves`` are the 26 unit moves in the tables' order and ``bits``
    the precision (:func:`precision_bits`).  ``seen`` and ``pos`` are zeroed lazily by the
    OS, ``g`` and ``rhs`` are never read before they are written: nothing here is O(cells)
    in memory touched."""
    qcost, terms = quantized_costs(np.asarray(moves, np.int64), climb_weight, climb_abs, bits)
    return DStar(np.empty(n_cells, np.float64), np.empty(n_cells, np.float64),
                 np.zeros(n_cells, np.uint8), np.zeros(n_cells, np.int64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.float64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.int64), qcost,
                 np.array([0, start, start, goal, 0, 0], np.int64),
                 np.array([0.0, terms[0], terms[1], terms[2], terms[3],
                           1.0 if climb_abs else 0.0, 0.0]))


def grow_heap(st: DStar) -> DStar:
    """The state with its heap arrays twice as long (the caller keeps the new tuple)."""
    size = int(st.ints[_SIZE])
    out = []
    for a in (st.hk1, st.hk2, st.hk3, st.hn):
        b = np.empty(2 * a.shape[0], a.dtype)
        b[:size] = a[:size]
        out.append(b)
    return st._replace(hk1=out[0], hk2=out[1], hk3=out[2], hn=out[3])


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
    """The quantized lower bound on W from flat cell ``a`` to flat cell ``b``: the octile
    distance with the quantized lengths plus kq times the climb, an exact integer."""
    ax, ay, az = _coords(a, px, pxy)
    bx, by, bz = _coords(b, px, pxy)
    x, y, z = abs(bx - ax), abs(by - ay), abs(bz - az)
    if x < y:
        x, y = y, x
    if y < z:
        y, z = z, y
    if x < y:
        x, y = y, x
    f = st.floats
    dz = bz - az
    climb = abs(dz) if f[_ABS] != 0.0 else max(dz, 0)
    return f[_Q3] * z + f[_Q2] * (y - z) + f[_Q1] * (x - y) + f[_KQ] * climb


@njit(cache=True, inline="always")
def _key(st, px, pxy, s):
    """The key of ``s``: Anytime D*'s (Likhachev et al. 2005) with its inflation 1 + δ for
    an infinitesimal δ, written out lexicographically.  With m = min(g, rhs) and
    H = h(start, s) + km: ``(m + H, H, m)`` for an overconsistent cell (g > rhs),
    ``(m + H, 0, m)`` otherwise.  See the module docstring."""
    gs, rs = _g(st, s), _rhs(st, s)
    m = min(gs, rs)
    big_h = _h(st, px, pxy, st.ints[_START], s) + st.floats[_KM]
    return m + big_h, big_h if gs > rs else 0.0, m


# ------------------------------------------------------------------ indexed binary heap
@njit(cache=True, inline="always")
def _key_less(a1, a2, a3, b1, b2, b3):
    """(a1, a2, a3) < (b1, b2, b3) lexicographically."""
    if a1 != b1:
        return a1 < b1
    if a2 != b2:
        return a2 < b2
    return a3 < b3


@njit(cache=True, inline="always")
def _less(st, i, j):
    return _key_less(st.hk1[i], st.hk2[i], st.hk3[i], st.hk1[j], st.hk2[j], st.hk3[j])


@njit(cache=True, inline="always")
def _swap(st, i, j):
    st.hk1[i], st.hk1[j] = st.hk1[j], st.hk1[i]
    st.hk2[i], st.hk2[j] = st.hk2[j], st.hk2[i]
    st.hk3[i], st.hk3[j] = st.hk3[j], st.hk3[i]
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
def _set_key(st, s, k1, k2, k3):
    """Insert ``s`` with key (k1, k2, k3), or move it to that key if it is queued."""
    if k1 != _INF and k1 > st.floats[_MAXK]:
        st.floats[_MAXK] = k1
    i = st.pos[s] - 1
    if i < 0:
        i = st.ints[_SIZE]
        st.ints[_SIZE] = i + 1
        st.hn[i] = s
        st.pos[s] = i + 1
        st.hk1[i], st.hk2[i], st.hk3[i] = k1, k2, k3
        _up(st, i)
        return
    lower = _key_less(k1, k2, k3, st.hk1[i], st.hk2[i], st.hk3[i])
    st.hk1[i], st.hk2[i], st.hk3[i] = k1, k2, k3
    if lower:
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
    st.hk1[i], st.hk2[i], st.hk3[i] = st.hk1[last], st.hk2[last], st.hk3[last]
    st.hn[i] = st.hn[last]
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
        c = st.qcost[d] + gv
        if c < best:
            best = c
    return best


@njit(cache=True, inline="always")
def _update_vertex(tables, st, u):
    gu, ru = _g(st, u), _rhs(st, u)
    if gu != ru:
        k1, k2, k3 = _key(st, tables.px, tables.pxy, u)
        _set_key(st, u, k1, k2, k3)
    elif st.pos[u]:
        _remove(st, u)


@njit(cache=True, inline="always")
def _expand(tables, st, u, gu, ru):
    """Fig. 5's expansion of the popped cell ``u``: settle it (overconsistent) or raise it
    to inf (underconsistent), and update the cells that reach it by one move."""
    blocked, move_offsets = tables.blocked, tables.move_offsets
    goal = st.ints[_GOAL]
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
            c = st.qcost[d] + ru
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
            if st.rhs[s] == st.qcost[d] + gu:
                st.rhs[s] = _best_successor_cost(tables, st, s)
            _update_vertex(tables, st, s)
        _update_vertex(tables, st, u)  # rhs(u) does not depend on g(u): no self-moves


@njit(cache=True, nogil=True, _nrt=False)
def _compute_steps(tables, st, limit):
    """ComputeShortestPath until the start is consistent and no queued key is below its
    key (Anytime D*'s stopping rule; the values are exact integers, so a tie is a tie), the
    heap might overflow in the next expansion, or ``limit`` expansions were made
    (``ints[4]`` counts them).  Returns 1 when done, 0 when it stopped early."""
    px, pxy = tables.px, tables.pxy
    while st.ints[_SIZE] > 0:
        if st.ints[_SIZE] + _ROOM > st.hk1.shape[0] or st.ints[_EXPANDED] >= limit:
            return 0
        start = st.ints[_START]
        u = st.hn[0]
        k1, k2, k3 = st.hk1[0], st.hk2[0], st.hk3[0]
        gs, rs = _g(st, start), _rhs(st, start)
        s1, s2, s3 = _key(st, px, pxy, start)
        if gs == rs and not _key_less(k1, k2, k3, s1, s2, s3):
            return 1
        gu, ru = _g(st, u), _rhs(st, u)
        n1, n2, n3 = _key(st, px, pxy, u)
        if _key_less(k1, k2, k3, n1, n2, n3):  # a key from before the start moved
            _set_key(st, u, n1, n2, n3)
            continue
        st.ints[_EXPANDED] += 1
        _expand(tables, st, u, gu, ru)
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
    st.floats[_KM] += _h(st, tables.px, tables.pxy, last, start)
    st.ints[_LAST] = start
    st.ints[_START] = start


def dstar_replan(tables, st: DStar, changed: np.ndarray, limit: int = np.iinfo(np.int64).max):
    """Apply the changed flat cells ``changed`` (``tables.blocked`` already updated), then
    ComputeShortestPath.  Returns ``(state, done)``; ``st.ints[4]`` holds this call's
    expansions and ``st.floats[6]`` the largest finite key ever queued (the caller checks it
    against :data:`EXACT_LIMIT`).  Heaps grow here, in Python, between slices."""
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
    """The plan from the start: follow the successor minimising c(s, s') + g(s') (Fig. 5,
    with the quantized costs), summing the moves' true costs from the start as A* does.
    Returns ``(flat path, cost)``; an empty path and ``inf`` when ``rhs(start)`` is
    infinite or the trace stalls."""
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
            c = st.qcost[d] + st.g[v]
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
    """rhs(start) in quanta (``2**-bits`` cells): the plan's quantized cost (inf: no path)."""
    start = st.ints[_START]
    return 0.0 if start == st.ints[_GOAL] else _rhs(st, start)
