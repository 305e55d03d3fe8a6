"""The tour's leg searches in slices: one exact search (a multi-target Dijkstra or an A*)
run a bounded number of expansions at a time, so the Python caller can stop it between two
slices (Ctrl-C, a time limit) and count its progress.  The caller sets the search up and
cleans up after an abandoned one (:mod:`antpath.tour.leg_search`): one compiled function,
so a process loads one more kernel from numba's cache, not three.

The loop is :func:`antpath._kernels.search._search_steps`, the one every exact search
runs; a slice ends when it has expanded its share, and the next call carries on with the
same heap, so a search cut into slices settles the same cells in the same order and
returns the same costs as one uninterrupted call.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .search import _room, _search_steps, _untouch


@njit(cache=True, nogil=True)
def search_slice(tables, cell_size, climb_weight, climb_abs, use_heuristic, targets, state,
                 g, out, hf, hg, hn, touched, counters, budget):
    """Run a search for up to ``budget`` more expansions.

    From ``tables.start`` to the sorted, unique flat ``targets`` (A* with
    ``use_heuristic``, whose one target must be ``tables.goal``), on the caller's workspace
    ``state`` and ``g`` (as long as ``blocked``) and the search's own ``out`` (the targets'
    costs), heap ``hf, hg, hn``, ``touched`` cells and ``counters`` = (heap size, cells
    touched, targets remaining, expanded, expansion limit, done), as
    :func:`antpath.tour.leg_search.begin_search` sets them up.  When every target is
    settled (or nothing more can be reached) ``counters[5]`` becomes 1 and ``state`` is all
    zero again; else call again with the arrays returned (the heap may have grown).
    Returns ``(hf, hg, hn, touched)``."""
    counters[4] = counters[3] + budget
    parent = np.empty(0, np.int64)
    while True:
        _search_steps(tables, (cell_size, climb_weight, climb_abs), use_heuristic, targets,
                      (state, g, parent, out, hf, hg, hn, touched), counters)
        if counters[0] == 0 or counters[2] == 0:
            _untouch(state, touched, counters[1])
            counters[5] = 1
            break
        if counters[3] >= counters[4]:
            break
        hf, hg, hn, touched = _room(hf, hg, hn, touched, counters[0], counters[1])
    return hf, hg, hn, touched
