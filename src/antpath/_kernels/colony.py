"""The ant colony's kernels: tour construction (eqs. 4-6) and the ACS local update, on the
pheromone store of :mod:`.pheromone` (which holds the global update, eqs. 7-9).  :mod:`.run`
strings them into whole runs."""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .grid import _MOVES, _coords, _legal
from .pheromone import Pheromone, cell_hash, ensure_row, row_of  # noqa: F401 (see below)
from .rng import _splitmix_next

# Pheromone stays importable here: numba's cache indexes pickle the types of a kernel's
# arguments by module and name, and an index written before the store moved to .pheromone
# names it here; so such an index loads and is found stale (recompiled) instead of raising.

#: How an ant builds its tour: ``alpha`` and the visibility table of eq. 4 (see
#: :func:`candidate_weights`), ``q0`` of eq. 5, the step cap, dead ends (backtrack or
#: discard) and the ACS local update of eq. 6 (``local_xi`` = 0 turns it off).  With a
#: non-empty ``guide`` (the ``guided`` preset, beyond the paper) the visibility is instead
#: ``eta_j = 1 / h_j`` with ``h_j = guide[B, 0] + |j - guide[B, 1:4]|`` for j's block B of
#: ``guide_b``³ cells (block index ``bx + by * guide_nx + bz * guide_nxy``): the coarse
#: cost-to-go of the block plus the distance to its anchor, in cells; ``beta`` is then
#: applied per candidate (``log_weights`` as for the table).
TourRule = namedtuple("TourRule", "alpha eta_pow_by_d2 log_weights q0 max_steps backtrack "
                                  "local_xi local_tau0 beta guide guide_b guide_nx guide_nxy",
                      defaults=(0.0, np.zeros((0, 4)), 1, 1, 1))

#: One ant's scratch arrays: its tabu list as an open-addressing hash set of cells
#: (``tabu_cells`` / ``tabu_stamps``, a power of two long; an entry counts only when it holds
#: the ant's stamp, so the set is never cleared), the shared cache of each cell's legal moves
#: (:func:`candidate_weights`), the stack of the tour being built, ``cells`` and ``dirs``,
#: room for the candidates of one move (``moves`` / ``weights``, 26 each) and, for the local
#: update, the edges the ant crossed in order (``crossed``, ``32 * cell + move``; as many as
#: the step cap, empty without a local update).
Workspace = namedtuple("Workspace", "tabu_cells tabu_stamps move_mask cells dirs moves "
                                    "weights crossed", defaults=(np.zeros(0, np.int64),))

#: Tours end to end: tour ``k`` is ``cells[offsets[k]:offsets[k + 1]]`` with moves
#: ``dirs[offsets[k]:offsets[k + 1] - 1]`` and cost ``costs[k]``; an ant that did not reach
#: the goal (``reached[k]`` false) holds an empty range.
Tours = namedtuple("Tours", "cells dirs offsets reached costs")


@njit(cache=True, inline="always")
def _tabu_slot(v, mask):
    """Home slot of cell ``v`` in a tabu set of ``mask + 1`` slots: the cell itself when the
    set has room for every cell of the map (no collisions, no hashing), else its hash."""
    return v if v <= mask else cell_hash(v, mask)


@njit(cache=True, inline="always")
def _is_tabu(workspace, v, stamp):
    keys, stamps = workspace.tabu_cells, workspace.tabu_stamps
    mask = keys.shape[0] - 1
    h = _tabu_slot(v, mask)
    while stamps[h] == stamp:
        if keys[h] == v:
            return True
        h = (h + 1) & mask
    return False


@njit(cache=True, inline="always")
def _make_tabu(workspace, v, stamp):
    # the caller sizes the set to at least twice the cells one ant can visit
    keys, stamps = workspace.tabu_cells, workspace.tabu_stamps
    mask = keys.shape[0] - 1
    h = _tabu_slot(v, mask)
    while stamps[h] == stamp:
        h = (h + 1) & mask
    keys[h] = v
    stamps[h] = stamp


#: maps of up to this many padded cells get a tabu set with a slot per cell
DIRECT_TABU_CELLS = 1 << 18


def tabu_size(stack: int, cells: int = 0) -> int:
    """Length of a tabu set for an ant whose stack holds ``stack`` cells on a map of
    ``cells`` padded cells: a power of two at least twice as many cells as it can visit, or
    -- on a map of at most :data:`DIRECT_TABU_CELLS` -- at least the map, so that each cell
    has its own slot (:func:`_tabu_slot`)."""
    size = 1 << max(6, int(2 * stack - 1).bit_length())
    if cells <= DIRECT_TABU_CELLS:
        size = max(size, 1 << int(cells - 1).bit_length())
    return size


@njit(cache=True)
def _legal_moves(tables, move_mask, u):
    """Fill ``move_mask[u]``: bit d set when move d out of ``u`` is legal (free target,
    corner rule), bit 26 marking the entry as filled.  Called once per cell, out of line."""
    blocked, move_offsets = tables.blocked, tables.move_offsets
    mask = np.uint32(1 << 26)
    for d in range(26):
        if not blocked[u + move_offsets[d]] and \
                _legal(blocked, u, d, tables.check_offsets, tables.check_counts):
            mask |= np.uint32(1 << d)
    move_mask[u] = mask
    return mask


@njit(cache=True, inline="always")
def _allowed_moves(tables, workspace, u, stamp, out_dirs):
    """The moves out of ``u`` to free, legal, non-tabu cells into ``out_dirs``; their number,
    or ``-1 - d`` when move ``d`` reaches the goal."""
    move_offsets, goal = tables.move_offsets, tables.goal
    mask = workspace.move_mask[u]
    if mask == 0:
        mask = _legal_moves(tables, workspace.move_mask, u)
    n = 0
    for d in range(26):
        if not (mask >> d) & 1:
            continue
        v = u + move_offsets[d]
        if _is_tabu(workspace, v, stamp):
            continue
        if v == goal:
            return -1 - d
        out_dirs[n] = d
        n += 1
    return n


@njit(cache=True, inline="always")
def _visibility(rule, guide, at, goal_at, out_dirs, n, out_eta):
    """eta**beta (or its log) of the ``n`` moves ``out_dirs`` from the cell at ``at``: from
    the distance table, or with ``guide`` (``rule.guide`` of a guided run, else ``None``,
    which spares compiling the guided branch) from the coarse cost-to-go field."""
    ux, uy, uz = at
    if guide is None:
        table = rule.eta_pow_by_d2
        ex, ey, ez = ux - goal_at[0], uy - goal_at[1], uz - goal_at[2]
        for i in range(n):
            d = out_dirs[i]
            ax = ex + _MOVES[d, 0]
            ay = ey + _MOVES[d, 1]
            az = ez + _MOVES[d, 2]
            out_eta[i] = table[ax * ax + ay * ay + az * az]
        return
    gb, gnx, gnxy, beta, log_weights = rule.guide_b, rule.guide_nx, rule.guide_nxy, \
        rule.beta, rule.log_weights
    for i in range(n):
        d = out_dirs[i]
        vx = ux + _MOVES[d, 0] - 1
        vy = uy + _MOVES[d, 1] - 1
        vz = uz + _MOVES[d, 2] - 1
        blk = vx // gb + (vy // gb) * gnx + (vz // gb) * gnxy
        hx = vx - guide[blk, 1]
        hy = vy - guide[blk, 2]
        hz = vz - guide[blk, 3]
        togo = guide[blk, 0] + np.sqrt(hx * hx + hy * hy + hz * hz)
        if log_weights:
            out_eta[i] = -beta * np.log(togo)
        elif beta == 5.0:  # Table 1's beta: no pow per candidate
            inv = 1.0 / togo
            inv2 = inv * inv
            out_eta[i] = inv2 * inv2 * inv
        else:
            out_eta[i] = togo ** -beta


@njit(cache=True, inline="always")
def _times_pheromone(pheromone, rule, u, out_dirs, n, out_weights):
    """``out_weights`` (eta**beta of each move) times tau**alpha of the move, or in log space
    plus alpha log tau and then scaled by the largest and exponentiated."""
    alpha = rule.alpha
    r = row_of(pheromone, u)
    rows = pheromone.rows
    if rule.log_weights:
        if n == 0:
            return
        for i in range(n):
            t = rows[r, out_dirs[i]] if r >= 0 else pheromone.background
            out_weights[i] += alpha * np.log(t)
        top = out_weights[0]
        for i in range(1, n):
            if out_weights[i] > top:
                top = out_weights[i]
        for i in range(n):
            out_weights[i] = np.exp(out_weights[i] - top)
    elif r < 0:
        t = pheromone.background
        f = t if alpha == 1.0 else t ** alpha
        for i in range(n):
            out_weights[i] *= f
    elif alpha == 1.0:
        for i in range(n):
            out_weights[i] *= rows[r, out_dirs[i]]
    else:
        for i in range(n):
            out_weights[i] *= rows[r, out_dirs[i]] ** alpha


@njit(cache=True, inline="always")
def candidate_weights(tables, pheromone, rule, workspace, u, at, goal_at, stamp, out_dirs,
                      out_weights, guide):
    """Allowed moves out of ``u`` and their weights tau**alpha * eta**beta (paper eq. 4).

    A move is allowed when its target is free, not tabu (in the ant's tabu set under
    ``stamp``) and legal under the corner rule.  Returns the number of allowed moves written to
    ``out_dirs`` / ``out_weights``, or ``-1 - d`` when the goal itself is reachable by move
    ``d``: as the distance to the goal tends to 0 its visibility -- and so its probability
    under eq. 4 -- tends to 1, and no detour can be cheaper than the direct move.

    The visibility eta_j = 1 / d(j, goal) enters as a lookup: d(j, goal)**2 is an integer,
    and ``rule.eta_pow_by_d2[d2] = (cell_size * sqrt(d2))**-beta`` for every d2 in the grid.
    With ``rule.log_weights`` the table holds ``log(eta**beta)`` instead and the weights are
    formed in log space and scaled by the largest before ``exp`` -- the same probabilities,
    without overflow or underflow when beta (or alpha) is large.

    ``at`` and ``goal_at`` are the padded coordinates (x, y, z) of ``u`` and of the goal: an
    ant carries its coordinates as it moves (:func:`walk_ant`) rather than recovering them
    from the flat index (six integer divisions) at every step.

    ``workspace.move_mask[u]`` caches which of the 26 moves out of ``u`` are legal (bit d),
    bit 26 marking the entry as filled; it is filled the first time an ant stands on ``u``,
    so the corner-rule checks are made once per cell, not once per visit.  Ants running in
    parallel may fill the same entry at once: they write the same value.

    The weights are formed in three passes over the allowed moves -- which moves, their
    visibility, their pheromone -- so that each loop holds one case only (table or guide,
    linear or log space).
    """
    n = _allowed_moves(tables, workspace, u, stamp, out_dirs)
    if n > 0:
        _visibility(rule, guide, at, goal_at, out_dirs, n, out_weights)
        _times_pheromone(pheromone, rule, u, out_dirs, n, out_weights)
    return n


@njit(cache=True)
def choose(out_weights, n, q0, state):
    """Pick an index in ``0..n-1``: greedy with probability q0 (eq. 5), else roulette (eq. 4).

    Returns ``(index, state)``.
    """
    if q0 > 0.0:
        state, q = _splitmix_next(state)
        if q < q0:
            best = 0
            for i in range(1, n):
                if out_weights[i] > out_weights[best]:
                    best = i
            return best, state
    total = 0.0
    for i in range(n):
        total += out_weights[i]
    state, r = _splitmix_next(state)
    if not total > 0.0:  # every weight underflowed: fall back to a uniform choice
        pick = int(r * n)
        return (pick if pick < n else n - 1), state
    target = r * total
    acc = 0.0
    for i in range(n):
        acc += out_weights[i]
        if acc > target:
            return i, state
    return n - 1, state


@njit(cache=True, inline="always")
def walk_ant(tables, pheromone, rule, workspace, max_steps, stamp, seed, guide):
    """One ant's tour from ``tables.start`` (paper sec. 3.2), within ``max_steps`` moves.

    The tour is a stack in ``workspace.cells`` / ``dirs``; a dead end either pops it
    (``rule.backtrack``; the dead cell stays tabu) or ends the ant (discard), within
    ``max_steps`` moves forward or back.  A cell is tabu when the ant's tabu set holds it
    under this ant's ``stamp`` (unique per ant of a run).  The ant only reads ``pheromone``,
    so ants may walk in parallel.  With ``rule.local_xi > 0`` it records the edges it crosses
    in ``workspace.crossed`` for :func:`local_update`: an ant never weighs an edge it has
    crossed (its target is tabu), so applying eq. 6 after the walk gives the numbers of
    applying it on the way.

    It allocates nothing, so it can be compiled without numba's reference counting
    (``_nrt=False``, as :func:`walk_one` and ``run._walk_share`` are): numba would otherwise
    count references, atomically, on every array it touches at every step
    (docs/benchmarks.md: the lab runs before and after).

    Returns ``(length_of_stack, reached, cost, steps, n_crossed)``, ``steps`` the moves
    made (forward and back).
    """
    start, goal, move_offsets, move_costs = (tables.start, tables.goal, tables.move_offsets,
                                             tables.move_costs)
    path_cells, path_dirs = workspace.cells, workspace.dirs
    record, crossed = rule.local_xi > 0.0, workspace.crossed
    backtrack, q0 = rule.backtrack, rule.q0
    dirs, weights = workspace.moves, workspace.weights
    px, pxy = tables.px, tables.pxy
    goal_at = _coords(goal, px, pxy)
    state = seed
    top = 0
    path_cells[0] = start
    _make_tabu(workspace, start, stamp)
    u = start
    ux, uy, uz = _coords(u, px, pxy)
    steps = 0
    n_crossed = 0
    reached = False
    while steps < max_steps:
        steps += 1
        n = candidate_weights(tables, pheromone, rule, workspace, u, (ux, uy, uz), goal_at,
                              stamp, dirs, weights, guide)
        if n == 0:
            if not backtrack or top == 0:
                break
            top -= 1
            u = path_cells[top]
            ux, uy, uz = _coords(u, px, pxy)
            continue
        if n < 0:
            d = -1 - n
        else:
            i, state = choose(weights, n, q0, state)
            d = dirs[i]
        if record:
            crossed[n_crossed] = 32 * u + d
            n_crossed += 1
        v = u + move_offsets[d]
        path_dirs[top] = d
        top += 1
        path_cells[top] = v
        _make_tabu(workspace, v, stamp)
        u = v
        ux += _MOVES[d, 0]
        uy += _MOVES[d, 1]
        uz += _MOVES[d, 2]
        if v == goal:
            reached = True
            break
    cost = 0.0
    if reached:
        for i in range(top):
            cost += move_costs[path_dirs[i]]
    return top + 1, reached, cost, steps, n_crossed


@njit(cache=True, nogil=True, _nrt=False)
def walk_one(tables, pheromone, rule, workspace, max_steps, stamp, seed, guide):
    """:func:`walk_ant` as a call of its own, compiled without reference counting."""
    return walk_ant(tables, pheromone, rule, workspace, max_steps, stamp, seed, guide)


@njit(cache=True)
def local_update(pheromone, rule, crossed, n):
    """The ACS local update tau <- (1 - xi) tau + xi tau0 (paper eq. 6) on the first ``n``
    edges of ``crossed`` (``32 * cell + move``), in order.  Returns the pheromone store."""
    xi, tau0 = rule.local_xi, rule.local_tau0
    for i in range(n):
        pheromone, r = ensure_row(pheromone, crossed[i] >> 5)
        d = crossed[i] & 31
        rows = pheromone.rows
        rows[r, d] = (1.0 - xi) * rows[r, d] + xi * tau0
    return pheromone


@njit(cache=True, inline="always")
def _stored(tours, pos, n):
    """``tours`` with room for ``n`` more cells after ``pos`` (grown by doubling)."""
    store_cells, store_dirs, offsets, reached, costs = tours
    if pos + n > store_cells.shape[0]:
        cap = max(2 * store_cells.shape[0], pos + n)
        grown_c = np.empty(cap, np.int64)
        grown_d = np.empty(cap, np.int64)
        for i in range(pos):  # loops, not slices: see ensure_row
            grown_c[i] = store_cells[i]
            grown_d[i] = store_dirs[i]
        return Tours(grown_c, grown_d, offsets, reached, costs)
    return tours


@njit(cache=True)
def construct(tables, pheromone, rule, workspace, tours, max_steps, first_stamp, seeds, guide):
    """All ants of one iteration, one after another (eq. 6 makes later ants see earlier ones).

    Ant ``k`` walks with the seed ``seeds[k]`` and the tabu stamp ``first_stamp + k`` in the
    workspace; the tours that reached the goal are copied one after another into ``tours``
    (``cells`` / ``dirs`` grown as needed, the per-ant arrays filled in place), so memory
    follows the tours, not ants x step cap.

    Returns ``(pheromone, tours, cheapest, steps)``, ``cheapest`` the ant of the cheapest
    tour that reached the goal (the first of equal costs) or -1 if none did, ``steps`` the
    moves all ants made.
    """
    work_cells, work_dirs = workspace.cells, workspace.dirs
    pos = 0
    cheapest = -1
    steps = 0
    for k in range(seeds.shape[0]):
        n, ok, c, s, n_crossed = walk_one(tables, pheromone, rule, workspace, max_steps,
                                          first_stamp + k, seeds[k], guide)
        if n_crossed:
            pheromone = local_update(pheromone, rule, workspace.crossed, n_crossed)
        steps += s
        tours.reached[k] = ok
        tours.costs[k] = c
        tours.offsets[k] = pos
        if ok:
            if cheapest < 0 or c < tours.costs[cheapest]:
                cheapest = k
            tours = _stored(tours, pos, n)
            for i in range(n):  # loops, not slices: see ensure_row
                tours.cells[pos + i] = work_cells[i]
            for i in range(n - 1):
                tours.dirs[pos + i] = work_dirs[i]
            pos += n
    tours.offsets[seeds.shape[0]] = pos
    return pheromone, tours, cheapest, steps
