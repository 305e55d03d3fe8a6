"""The tour's leg searches in slices: one exact search (a multi-target Dijkstra or an A*)
run a bounded number of expansions at a time, so the Python caller can stop it between two
slices (Ctrl-C, a time limit) and count its progress; and the octile lower bounds on W
between waypoints that stand in for the legs not searched yet.

The loop is :func:`antpath._kernels.search._search_steps`, the one every exact search
runs; a slice ends when it has expanded its share, and the next call carries on with the
same heap, so a search cut into slices settles the same cells in the same order and
returns the same costs as one uninterrupted call.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import _coords, _lower_bound
from .search import _room, _search_steps, _untouch

_INF = np.inf


@njit(cache=True, nogil=True)
def begin_search(tables, cell_size, climb_weight, climb_abs, use_heuristic, targets, state,
                 g):
    """Start a search from ``tables.start`` to the sorted, unique flat ``targets`` (A* with
    ``use_heuristic``, whose one target must be ``tables.goal``).

    ``state`` (all zero) and ``g`` are the caller's workspace, as long as ``blocked``.
    Returns the search's own arrays ``(out, hf, hg, hn, touched, counters)`` for
    :func:`search_slice`; ``counters`` = (heap size, cells touched, targets remaining,
    expanded, expansion limit, done)."""
    px, pxy, start, goal = tables.px, tables.pxy, tables.start, tables.goal
    out = np.full(targets.shape[0], _INF)
    touched = np.empty(1024, np.int64)
    hf = np.empty(1024, np.float64)
    hg = np.empty(1024, np.float64)
    hn = np.empty(1024, np.int64)
    g[start] = 0.0
    state[start] = 1
    touched[0] = start
    h0 = 0.0
    if use_heuristic:
        gx, gy, gz = _coords(goal, px, pxy)
        sx, sy, sz = _coords(start, px, pxy)
        h0 = _lower_bound(sx - gx, sy - gy, sz - gz, gz - sz, cell_size, climb_weight,
                          climb_abs)
    hf[0], hg[0], hn[0] = h0, 0.0, start
    counters = np.array([1, 1, targets.shape[0], 0, 0, 0], np.int64)
    return out, hf, hg, hn, touched, counters


@njit(cache=True, nogil=True)
def search_slice(tables, cell_size, climb_weight, climb_abs, use_heuristic, targets, state,
                 g, out, hf, hg, hn, touched, counters, budget):
    """Run the search begun by :func:`begin_search` for up to ``budget`` more expansions.

    When every target is settled (or nothing more can be reached) ``counters[5]`` becomes 1
    and ``state`` is all zero again; else call again with the arrays returned (the heap may
    have grown).  A search abandoned half-way leaves ``state`` dirty: :func:`abandon`.
    Returns ``(hf, hg, hn, touched)``."""
    counters[4] = counters[3] + budget
    parent = np.empty(0, np.int64)
    while True:
        _search_steps(tables, cell_size, climb_weight, climb_abs, use_heuristic, targets,
                      state, g, parent, out, hf, hg, hn, touched, counters)
        if counters[0] == 0 or counters[2] == 0:
            _untouch(state, touched, counters[1])
            counters[5] = 1
            break
        if counters[3] >= counters[4]:
            break
        hf, hg, hn, touched = _room(hf, hg, hn, touched, counters[0], counters[1])
    return hf, hg, hn, touched


@njit(cache=True, nogil=True)
def abandon(state, touched, counters):
    """Leave ``state`` all zero after a search stopped before it was done."""
    _untouch(state, touched, counters[1])
    counters[1] = 0


@njit(cache=True, nogil=True)
def lower_bounds(flat, px, pxy, cell_size, climb_weight, climb_abs):
    """``bounds[a, b]``: the consistent lower bound on W from cell ``flat[a]`` to
    ``flat[b]`` (octile distance in 26 moves plus the climb it must make), the bound every
    A* here steers by; it equals the exact leg when nothing is in the way."""
    n = flat.shape[0]
    out = np.zeros((n, n))
    for a in range(n):
        ax, ay, az = _coords(flat[a], px, pxy)
        for b in range(n):
            if a != b:
                bx, by, bz = _coords(flat[b], px, pxy)
                out[a, b] = _lower_bound(ax - bx, ay - by, az - bz, bz - az, cell_size,
                                         climb_weight, climb_abs)
    return out
