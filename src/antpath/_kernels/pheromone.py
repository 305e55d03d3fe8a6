"""The lazy pheromone store of the ant colony and its global update (paper eqs. 7-9) with
the MAX-MIN clamp; :mod:`.colony`'s ants read it, :mod:`.run` updates it every iteration."""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

#: The lazy pheromone store: the pheromone of move ``d`` out of cell ``u`` is
#: ``rows[r, d]`` when cell ``u`` has a row ``r`` (``row_cells[r] == u``), else
#: ``background``; ``nrows`` rows are in use.  ``index`` is an open-addressing hash table
#: (a power of two long, at most half full) of row numbers (-1: empty), keyed by the row's
#: cell, so the store's size follows the cells with a row, not the map.
Pheromone = namedtuple("Pheromone", "index row_cells rows nrows background")


# Pheromone storage (:class:`Pheromone`).  A cell gets a row only when pheromone on one of
# its out-edges first differs from the value every untouched edge shares; until then its edges
# hold ``background``, a single number that evaporates and is clamped exactly like a stored
# value would be.  This is exact (the same numbers as a dense table) and the memory is
# proportional to the cells on deposited paths, not to the map.
#
# The kernels called once per move or per deposited edge are inlined (``inline="always"``):
# passing named tuples through a compiled call, or carrying one through a loop, costs time on
# every step.

@njit(cache=True, inline="always")
def cell_hash(u, mask):
    """The home slot of cell ``u`` in an open-addressing table of ``mask + 1`` slots."""
    h = np.uint64(u) * np.uint64(0x9E3779B97F4A7C15)
    return np.int64((h ^ (h >> np.uint64(29))) & np.uint64(mask))


@njit(cache=True, inline="always")
def row_of(pheromone, u):
    """The pheromone row of cell ``u``, or -1 when it has none."""
    index, row_cells = pheromone.index, pheromone.row_cells
    mask = index.shape[0] - 1
    h = cell_hash(u, mask)
    while True:
        r = index[h]
        if r < 0 or row_cells[r] == u:
            return r
        h = (h + 1) & mask


@njit(cache=True)
def _rebuilt_index(row_cells, nrows, size):
    index = np.full(size, -1, np.int32)
    mask = size - 1
    for r in range(nrows):
        h = cell_hash(row_cells[r], mask)
        while index[h] >= 0:
            h = (h + 1) & mask
        index[h] = r
    return index


@njit(cache=True)
def new_pheromone(background):
    """An empty store: every edge holds ``background``, no cell has a row yet."""
    return Pheromone(np.full(2048, -1, np.int32), np.empty(1024, np.int64),
                     np.empty((1024, 26), np.float64), 0, background)


@njit(cache=True, inline="always")
def ensure_row(pheromone, u):
    """Give cell ``u`` a pheromone row (filled with the background) if it has none.

    Returns ``(pheromone, row)``: the store (new when a row was added) and ``u``'s row."""
    r = row_of(pheromone, u)
    if r >= 0:
        return pheromone, r
    index, row_cells, rows, nrows, background = pheromone
    if nrows == rows.shape[0]:
        # copied by loops: a slice assignment brings numba's broadcasting checks and their
        # error messages, seconds of compile time for nothing
        grown = np.empty((rows.shape[0] * 2, 26), np.float64)
        grown_cells = np.empty(rows.shape[0] * 2, np.int64)
        for r in range(nrows):
            grown_cells[r] = row_cells[r]
            for d in range(26):
                grown[r, d] = rows[r, d]
        rows, row_cells = grown, grown_cells
    for d in range(26):
        rows[nrows, d] = background
    row_cells[nrows] = u
    if 2 * (nrows + 1) > index.shape[0]:
        index = _rebuilt_index(row_cells, nrows + 1, 2 * index.shape[0])
    else:
        mask = index.shape[0] - 1
        h = cell_hash(u, mask)
        while index[h] >= 0:
            h = (h + 1) & mask
        index[h] = nrows
    return Pheromone(index, row_cells, rows, nrows + 1, background), nrows


@njit(cache=True)
def reset_pheromone(pheromone, background):
    """Every edge back to ``background`` (MAX-MIN reinitialisation); rows are dropped."""
    index = pheromone.index
    for h in range(index.shape[0]):  # a loop, not index[:] = -1: see ensure_row
        index[h] = -1
    return Pheromone(index, pheromone.row_cells, pheromone.rows, 0, background)


@njit(cache=True)
def reset_rows(pheromone, cells, value):
    """Every out-edge of each cell of ``cells`` (flat indices) back to ``value`` (rows
    created as needed): the repair of a store around cells whose state changed.  Returns
    the pheromone store."""
    for i in range(cells.shape[0]):
        pheromone, r = ensure_row(pheromone, cells[i])
        rows = pheromone.rows
        for d in range(26):
            rows[r, d] = value
    return pheromone


@njit(cache=True)
def evaporate(rows, nrows, persistence):
    """tau <- rho * tau on every stored edge (paper eq. 7, rho = persistence)."""
    for r in range(nrows):
        for d in range(26):
            rows[r, d] *= persistence


@njit(cache=True, inline="always")
def deposit(pheromone, cells, dirs, a, b, model, q, cost, move_costs):
    """One ant's deposit on its path ``cells[a:b]`` with moves ``dirs[a:b - 1]`` (eqs. 8-9).

    ``model`` 0 ant-cycle ``Q / W`` (``cost`` = the path's W), 1 ant-quantity ``Q / w_ij``
    (the move's cost ``move_costs[d]``), 2 ant-density ``Q``.  A cell without a pheromone row
    gets one holding the background first.  Returns the pheromone store.
    """
    for i in range(a, b - 1):
        d = dirs[i]
        pheromone, r = ensure_row(pheromone, cells[i])
        rows = pheromone.rows
        if model == 0:
            rows[r, d] += q / cost
        elif model == 1:
            rows[r, d] += q / move_costs[d]
        else:
            rows[r, d] += q
    return pheromone


@njit(cache=True)
def clamp(rows, nrows, tau_min, tau_max):
    """Keep every stored pheromone value in [tau_min, tau_max] (MAX-MIN Ant System)."""
    for r in range(nrows):
        for d in range(26):
            t = rows[r, d]
            if t < tau_min:
                rows[r, d] = tau_min
            elif t > tau_max:
                rows[r, d] = tau_max


@njit(cache=True, inline="always")
def _clamped(t, tau_min, tau_max):
    if t < tau_min:
        return tau_min
    if t > tau_max:
        return tau_max
    return t


@njit(cache=True)
def _one_tour_update(pheromone, depositors, move_costs, persistence, model, q, tau_min,
                     tau_max):
    """:func:`global_update` of a bounded run whose one depositor is a simple path (the
    iteration-best or best-so-far tour), in one pass over the store instead of two: every
    stored edge evaporated and clamped at once (a flat loop the compiler vectorises), then
    the tour's edges set to the clamp of their evaporated value plus the deposit.  The same
    operations on the same numbers as evaporate, deposit, clamp.  Returns ``(done, store)``,
    ``done`` False when the tour crosses an edge twice (the caller then takes the general
    way; the store then has rows for the tour's cells and is otherwise unchanged)."""
    cells, dirs, offsets, _, costs = depositors
    a, b = offsets[0], offsets[1]
    n = max(b - a - 1, 0)
    for i in range(a, b - 1):  # rows first: a new row holds the background, evaporated below
        pheromone, _ = ensure_row(pheromone, cells[i])
    index, row_cells, rows, nrows, background = pheromone
    cycle = q / costs[0] if model == 0 and n > 0 else 0.0  # (before the store changes)
    at = np.empty(n, np.int64)
    before = np.empty(n, np.float64)
    for i in range(n):
        r = row_of(pheromone, cells[a + i])
        d = dirs[a + i]
        if rows[r, d] < 0.0:  # crossed before: undo the marks
            for j in range(i):
                rows[at[j] // 26, at[j] % 26] = before[j]
            return False, pheromone
        at[i], before[i] = 26 * r + d, rows[r, d]
        rows[r, d] = -1.0  # pheromone is never negative: marks an edge of this tour
    flat = rows.reshape(-1)
    for i in range(26 * nrows):
        flat[i] = _clamped(flat[i] * persistence, tau_min, tau_max)
    for i in range(n):
        if model == 0:
            share = cycle
        elif model == 1:
            share = q / move_costs[at[i] % 26]
        else:
            share = q
        flat[at[i]] = _clamped(before[i] * persistence + share, tau_min, tau_max)
    return True, Pheromone(index, row_cells, rows, nrows,
                           _clamped(background * persistence, tau_min, tau_max))


@njit(cache=True)
def global_update(pheromone, depositors, move_costs, persistence, model, q, bounded, tau_min,
                  tau_max):
    """One iteration's global update (paper eqs. 7-9) and the MAX-MIN clamp, in one call.

    Evaporates every stored edge and the background (``tau <- rho tau``, rho =
    ``persistence``), then adds the share of each tour of ``depositors`` (a :class:`~.colony.Tours`;
    an empty range deposits nothing) by ``model`` as in :func:`deposit`.  With ``bounded``
    every value, the background included, is then clamped to ``[tau_min, tau_max]``.
    Returns the pheromone store.  A bounded run with one depositing tour takes
    :func:`_one_tour_update`, the same numbers in one pass over the store.
    """
    if bounded and depositors.offsets.shape[0] == 2 and tau_min <= tau_max:
        done, pheromone = _one_tour_update(pheromone, depositors, move_costs, persistence,
                                           model, q, tau_min, tau_max)
        if done:
            return pheromone
    index, row_cells, rows, nrows, background = pheromone
    evaporate(rows, nrows, persistence)
    pheromone = Pheromone(index, row_cells, rows, nrows, background * persistence)
    cells, dirs, offsets, _, costs = depositors
    for k in range(offsets.shape[0] - 1):
        pheromone = deposit(pheromone, cells, dirs, offsets[k], offsets[k + 1], model, q,
                            costs[k], move_costs)
    index, row_cells, rows, nrows, background = pheromone
    if bounded:
        clamp(rows, nrows, tau_min, tau_max)
        if background < tau_min:
            background = tau_min
        elif background > tau_max:
            background = tau_max
    return Pheromone(index, row_cells, rows, nrows, background)
