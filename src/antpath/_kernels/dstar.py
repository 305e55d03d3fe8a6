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

**Sparse state.**  The search keeps its values only for the cells it touches: an
open-addressing hash table maps a flat cell to a *slot*, and the slots' arrays hold the
cell, g, rhs and heap position.  Cells never touched have g = rhs = inf.  So a search costs
memory in proportion to what it reaches, not to the map: the first search of a flight on a
7.8 M-cell map touches a few kilobytes, not fresh pages of four map-sized arrays (which on
the benchmark machine cost 10-20 µs a page fault, more than the search).

Every array lives in one :data:`DStar` tuple that the caller keeps between calls:

``hkeys``, ``hslot``  the hash table (flat cell + 1, 0 for an empty entry; its slot),
                 a power of two long, at most half full;
``cell``, ``g``, ``rhs``, ``via``, ``pos``  per slot: the cell, its values, the move to
                 a successor that gives rhs (-1 if none), 1 + its index in the heap (0 if
                 not queued);
``hk1``, ``hk2``, ``hk3``, ``hs``  the indexed binary min-heap (keys and slots);
``qcost``        the 26 moves' quantized costs;
``ints``         [heap size, start, last start, goal, expanded, changes done, slots used];
``floats``       [km, q1, q2, q3, kq, climb is abs (0/1), largest finite key queued].

One compiled call, :func:`dstar_replan`, makes a whole replan: it moves the start, applies
the changed cells, runs ComputeShortestPath and traces the plan.  Its loops run compiled
without reference counting (``_nrt=False``, see :mod:`.search`): they stop when an array
might overflow, and the call grows the arrays (doubling, rehashing) and resumes them.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .grid import _coords, _legal

DStar = namedtuple("DStar", "hkeys hslot cell g rhs via pos hk1 hk2 hk3 hs qcost ints floats")

_INF = np.inf
_SIZE, _START, _LAST, _GOAL, _EXPANDED, _DONE, _SLOTS = 0, 1, 2, 3, 4, 5, 6
_KM, _Q1, _Q2, _Q3, _KQ, _ABS, _MAXK = 0, 1, 2, 3, 4, 5, 6
_ROOM = 28  # most heap entries or new slots one expansion (or one changed cell) can add
_FIB = -7046029254386353131  # 0x9E3779B97F4A7C15, Fibonacci hashing, as an int64
_NO_LIMIT = np.iinfo(np.int64).max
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


def new_dstar(start: int, goal: int, moves: np.ndarray, climb_weight: float,
              climb_abs: bool, bits: int, capacity: int = 1024) -> DStar:
    """A fresh state for a search towards ``goal`` from ``start`` (flat cells); ``moves``
    are the 26 unit moves in the tables' order and ``bits`` the precision
    (:func:`precision_bits`).  Nothing here depends on the map's size: the first
    :func:`dstar_replan` queues the goal (Fig. 5's Initialize()) and the arrays grow with
    the cells the searches touch."""
    qcost, terms = quantized_costs(np.asarray(moves, np.int64), climb_weight, climb_abs, bits)
    return DStar(np.zeros(2 * capacity, np.int64), np.empty(2 * capacity, np.int64),
                 np.empty(capacity, np.int64), np.empty(capacity, np.float64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.int64),
                 np.empty(capacity, np.int64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.float64),
                 np.empty(capacity, np.float64), np.empty(capacity, np.int64), qcost,
                 np.array([0, start, start, goal, 0, 0, 0], np.int64),
                 np.array([0.0, terms[0], terms[1], terms[2], terms[3],
                           1.0 if climb_abs else 0.0, 0.0]))


# ------------------------------------------------------------------ the sparse state
@njit(cache=True, inline="always")
def _bucket(s, mask):
    h = s * _FIB
    return (h ^ (h >> 29)) & mask


@njit(cache=True, inline="always")
def _find(st, s):
    """The slot of flat cell ``s``, or -1 if the searches never touched it."""
    mask = st.hkeys.shape[0] - 1
    i = _bucket(s, mask)
    while True:
        k = st.hkeys[i]
        if k == s + 1:
            return st.hslot[i]
        if k == 0:
            return -1
        i = (i + 1) & mask


@njit(cache=True, inline="always")
def _slot(st, s):
    """The slot of ``s``, made (g = rhs = inf, not queued) if it has none; the caller has
    checked that there is room (:func:`_has_room`)."""
    mask = st.hkeys.shape[0] - 1
    i = _bucket(s, mask)
    while True:
        k = st.hkeys[i]
        if k == s + 1:
            return st.hslot[i]
        if k == 0:
            break
        i = (i + 1) & mask
    j = st.ints[_SLOTS]
    st.ints[_SLOTS] = j + 1
    st.hkeys[i] = s + 1
    st.hslot[i] = j
    st.cell[j] = s
    st.g[j] = _INF
    st.rhs[j] = _INF
    st.via[j] = -1
    st.pos[j] = 0
    return j


@njit(cache=True, inline="always")
def _has_room(st, slots, entries):
    """Whether ``slots`` new slots and ``entries`` heap entries fit (the hash table kept at
    most half full)."""
    n = st.ints[_SLOTS] + slots
    return (n <= st.cell.shape[0] and 2 * n <= st.hkeys.shape[0]
            and st.ints[_SIZE] + entries <= st.hk1.shape[0])


@njit(cache=True, inline="always")
def _copied(a, n, length):
    out = np.empty(length, a.dtype)
    out[:n] = a[:n]
    return out


@njit(cache=True)
def _grown(st, slots, entries):
    """The state with room for ``slots`` more slots and ``entries`` more heap entries
    (arrays doubled as often as needed, the hash table rebuilt at its new size)."""
    n, size = st.ints[_SLOTS], st.ints[_SIZE]
    scap, qcap = st.cell.shape[0], st.hk1.shape[0]
    while n + slots > scap:
        scap *= 2
    while size + entries > qcap:
        qcap *= 2
    cell, g, rhs, via, pos = st.cell, st.g, st.rhs, st.via, st.pos
    if scap != cell.shape[0]:
        cell, g = _copied(cell, n, scap), _copied(g, n, scap)
        rhs, pos = _copied(rhs, n, scap), _copied(pos, n, scap)
        via = _copied(via, n, scap)
    hk1, hk2, hk3, hs = st.hk1, st.hk2, st.hk3, st.hs
    if qcap != hk1.shape[0]:
        hk1, hk2 = _copied(hk1, size, qcap), _copied(hk2, size, qcap)
        hk3, hs = _copied(hk3, size, qcap), _copied(hs, size, qcap)
    hkeys, hslot = st.hkeys, st.hslot
    if 2 * (n + slots) > hkeys.shape[0]:
        hcap = hkeys.shape[0]
        while 2 * (n + slots) > hcap:
            hcap *= 2
        hkeys, hslot = np.zeros(hcap, np.int64), np.empty(hcap, np.int64)
        mask = hcap - 1
        for j in range(n):
            i = _bucket(cell[j], mask)
            while hkeys[i] != 0:
                i = (i + 1) & mask
            hkeys[i] = cell[j] + 1
            hslot[i] = j
    return DStar(hkeys, hslot, cell, g, rhs, via, pos, hk1, hk2, hk3, hs, st.qcost, st.ints,
                 st.floats)


# ------------------------------------------------------------------------- values, keys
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
def _key(st, px, pxy, j):
    """The key of slot ``j``: Anytime D*'s (Likhachev et al. 2005) with its inflation 1 + δ
    for an infinitesimal δ, written out lexicographically.  With m = min(g, rhs) and
    H = h(start, s) + km: ``(m + H, H, m)`` for an overconsistent cell (g > rhs),
    ``(m + H, 0, m)`` otherwise.  See the module docstring."""
    gs, rs = st.g[j], st.rhs[j]
    m = min(gs, rs)
    big_h = _h(st, px, pxy, st.ints[_START], st.cell[j]) + st.floats[_KM]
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
    st.hs[i], st.hs[j] = st.hs[j], st.hs[i]
    st.pos[st.hs[i]] = i + 1
    st.pos[st.hs[j]] = j + 1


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
def _set_key(st, j, k1, k2, k3):
    """Insert slot ``j`` with key (k1, k2, k3), or move it to that key if it is queued."""
    if k1 != _INF and k1 > st.floats[_MAXK]:
        st.floats[_MAXK] = k1
    i = st.pos[j] - 1
    if i < 0:
        i = st.ints[_SIZE]
        st.ints[_SIZE] = i + 1
        st.hs[i] = j
        st.pos[j] = i + 1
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
def _remove(st, j):
    i = st.pos[j] - 1
    if i < 0:
        return
    last = st.ints[_SIZE] - 1
    st.ints[_SIZE] = last
    st.pos[j] = 0
    if i == last:
        return
    st.hk1[i], st.hk2[i], st.hk3[i] = st.hk1[last], st.hk2[last], st.hk3[last]
    st.hs[i] = st.hs[last]
    st.pos[st.hs[i]] = i + 1
    _up(st, i)
    _down(st, st.pos[st.hs[i]] - 1)


# ------------------------------------------------------------------------ D* Lite steps
@njit(cache=True, inline="always")
def _best_successor_cost(tables, st, u):
    """rhs(u) from its definition, min over legal moves u -> v of c(u, v) + g(v), and the
    first move that gives it (-1 if rhs is inf)."""
    blocked, move_offsets = tables.blocked, tables.move_offsets
    best, best_d = _INF, -1
    if blocked[u]:
        return best, best_d
    for d in range(26):
        v = u + move_offsets[d]
        if blocked[v]:
            continue
        j = _find(st, v)
        if j < 0:
            continue
        c = st.qcost[d] + st.g[j]
        if c >= best or not _legal(blocked, u, d, tables.check_offsets, tables.check_counts):
            continue
        best, best_d = c, d
    return best, best_d


@njit(cache=True, inline="always")
def _update_vertex(tables, st, j):
    if st.g[j] != st.rhs[j]:
        k1, k2, k3 = _key(st, tables.px, tables.pxy, j)
        _set_key(st, j, k1, k2, k3)
    elif st.pos[j]:
        _remove(st, j)


@njit(cache=True, inline="always")
def _expand(tables, st, i):
    """Fig. 5's expansion of the popped slot ``i``: settle it (overconsistent) or raise it
    to inf (underconsistent), and update the cells that reach it by one move."""
    blocked, move_offsets = tables.blocked, tables.move_offsets
    goal = st.ints[_GOAL]
    u, gu, ru = st.cell[i], st.g[i], st.rhs[i]
    if gu > ru:  # overconsistent: settle g, lower the rhs of the predecessors
        st.g[i] = ru
        _remove(st, i)
        for d in range(26):
            s = u - move_offsets[d]  # s reaches u by move d
            if blocked[s] or s == goal:
                continue
            if not _legal(blocked, s, d, tables.check_offsets, tables.check_counts):
                continue
            j = _slot(st, s)
            c = st.qcost[d] + ru
            if c < st.rhs[j]:
                st.rhs[j] = c
                st.via[j] = d
                _update_vertex(tables, st, j)
    else:  # underconsistent: raise g to inf, recompute who relied on it
        st.g[i] = _INF
        for d in range(26):
            s = u - move_offsets[d]
            if blocked[s] or s == goal:
                continue
            j = _find(st, s)
            if j < 0 or st.via[j] != d:   # rhs(s) does not come from u
                continue
            st.rhs[j], st.via[j] = _best_successor_cost(tables, st, s)
            _update_vertex(tables, st, j)
        _update_vertex(tables, st, i)  # rhs(u) does not depend on g(u): no self-moves


@njit(cache=True, nogil=True, _nrt=False)
def _compute_steps(tables, st, start_slot, limit):
    """ComputeShortestPath until the start is consistent and no queued key is below its
    key (Anytime D*'s stopping rule; the values are exact integers, so a tie is a tie), an
    array might overflow in the next expansion, or ``limit`` expansions were made
    (``ints[4]`` counts them).  Returns 1 when done, 0 when it stopped early."""
    px, pxy = tables.px, tables.pxy
    js = start_slot
    while st.ints[_SIZE] > 0:
        if not _has_room(st, _ROOM, _ROOM) or st.ints[_EXPANDED] >= limit:
            return 0
        i = st.hs[0]
        k1, k2, k3 = st.hk1[0], st.hk2[0], st.hk3[0]
        if st.g[js] == st.rhs[js]:
            s1, s2, s3 = _key(st, px, pxy, js)
            if not _key_less(k1, k2, k3, s1, s2, s3):
                return 1
        n1, n2, n3 = _key(st, px, pxy, i)
        if _key_less(k1, k2, k3, n1, n2, n3):  # a key from before the start moved
            _set_key(st, i, n1, n2, n3)
            continue
        st.ints[_EXPANDED] += 1
        _expand(tables, st, i)
    return 1


@njit(cache=True, nogil=True, _nrt=False)
def _changed_steps(tables, st, cells):
    """Apply the changed flat cells ``cells`` (the blocked table already updated): the rhs
    of each changed cell and of its 26 neighbours (the box of any move that touches a cell
    lies within one cell of the move's source) is recomputed from its definition -- except
    where it is known to stay inf: around a cell that became blocked, a cell the searches
    never touched (or whose rhs is inf) loses moves but had none with a finite cost.  Next
    to a cell that became free, an untouched cell gets a slot only if it gains a finite rhs
    (a box that opened).  Resumes at ``ints[5]``; returns 1 when all cells are done."""
    blocked, goal = tables.blocked, st.ints[_GOAL]
    while st.ints[_DONE] < cells.shape[0]:
        if not _has_room(st, 27, 27 * _ROOM):
            return 0
        c = cells[st.ints[_DONE]]
        closed = blocked[c] != 0
        for d in range(27):
            u = c if d == 26 else c + tables.move_offsets[d]
            if u == goal:
                continue
            j = _find(st, u)
            if closed:
                if j < 0 or (st.rhs[j] == _INF and st.g[j] == _INF):
                    continue
                st.rhs[j], st.via[j] = _best_successor_cost(tables, st, u)
            else:
                r, via = _best_successor_cost(tables, st, u)
                if j < 0:
                    if r == _INF:
                        continue
                    j = _slot(st, u)
                st.rhs[j], st.via[j] = r, via
            _update_vertex(tables, st, j)
        st.ints[_DONE] += 1
    return 1


@njit(cache=True, inline="always")
def _trace(tables, st):
    """The plan from the start, as 0-based cells ``(n, 3)``: follow each cell's ``via`` move
    (a successor minimising c(s, s') + g(s'), Fig. 5's choice, since rhs = min over them
    and every cell on the way is consistent when ComputeShortestPath is done), summing the
    moves' true costs from the start as A* does.  Returns ``(cells, cost)``; no cells and
    ``inf`` when ``rhs(start)`` is infinite.  One hash probe a step, where a scan of the 26
    successors would cost 26."""
    blocked, move_offsets, move_costs = tables.blocked, tables.move_offsets, tables.move_costs
    px, pxy = tables.px, tables.pxy
    start, goal = st.ints[_START], st.ints[_GOAL]
    j = _find(st, start)
    if start != goal and (j < 0 or st.rhs[j] == _INF):
        return np.empty((0, 3), np.int64), _INF
    out = np.empty((64, 3), np.int64)
    n = 0
    cost = 0.0
    u = start
    while True:
        if n == out.shape[0]:
            grown = np.empty((2 * n, 3), np.int64)
            grown[:n] = out
            out = grown
        x, y, z = _coords(u, px, pxy)
        out[n, 0], out[n, 1], out[n, 2] = x - 1, y - 1, z - 1
        n += 1
        if u == goal:
            break
        d = st.via[j]
        v = u + move_offsets[d]
        k = _find(st, v)
        # the invariant rhs(u) = c(u, via) + g(via) holds by construction; checked anyway
        if (d < 0 or k < 0 or n > st.ints[_SLOTS] or st.qcost[d] + st.g[k] != st.rhs[j]
                or blocked[v]
                or not _legal(blocked, u, d, tables.check_offsets, tables.check_counts)):
            return np.empty((0, 3), np.int64), _INF
        cost += move_costs[d]
        u, j = v, k
    return out[:n].copy(), cost


@njit(cache=True, nogil=True)
def dstar_replan(tables, st, start, changed, limit=_NO_LIMIT):
    """One replan in one call: the UAV is at flat cell ``start`` and the flat cells
    ``changed`` changed state (``tables.blocked`` already updated).

    As Fig. 5: ``km += h(last, start)`` when the start moved (at every move, which keeps
    the queued keys lower bounds whether or not the map changed), then the changed cells'
    rhs, then ComputeShortestPath, then the plan.  The first call queues the goal
    (Initialize()).  Returns ``(state, done, flat path, cost, expanded)``: the state to
    keep (a new tuple when an array grew), whether the search finished within ``limit``
    expansions, the plan as 0-based cells ``(n, 3)`` (none if there is no path) and its
    true cost W (``inf`` if none).
    ``st.floats[6]`` holds the largest finite key ever queued, which the caller checks
    against :data:`EXACT_LIMIT`."""
    px, pxy = tables.px, tables.pxy
    ints = st.ints
    if not _has_room(st, 2, 2):
        st = _grown(st, 2, 2)
    if ints[_SLOTS] == 0:
        goal = ints[_GOAL]
        jg = _slot(st, goal)
        st.rhs[jg] = 0.0   # via stays -1: the goal has no successor to follow
        _update_vertex(tables, st, jg)
    if start != ints[_START]:
        st.floats[_KM] += _h(st, px, pxy, ints[_LAST], start)
        ints[_LAST] = start
        ints[_START] = start
    start_slot = _slot(st, start)
    ints[_DONE] = 0
    ints[_EXPANDED] = 0
    while not _changed_steps(tables, st, changed):
        st = _grown(st, 27, 27 * _ROOM)
    while not _compute_steps(tables, st, start_slot, limit):
        if ints[_EXPANDED] >= limit:
            return st, False, np.empty((0, 3), np.int64), _INF, ints[_EXPANDED]
        st = _grown(st, _ROOM, _ROOM)
    path, cost = _trace(tables, st)
    return st, True, path, cost, ints[_EXPANDED]
