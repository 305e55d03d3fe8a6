"""Whole colony runs in one compiled call: the iterations of paper sec. 3 -- tours (in parallel
threads when no ant can see another's), local search, best-so-far, MAX-MIN bounds, global
update, reinitialisation, history and stop rules -- with no Python between iterations."""

from __future__ import annotations

import math
from collections import namedtuple
from contextlib import contextmanager

import numba
import numpy as np
from numba import njit, prange

from .atomic import fetch_add
from .colony import (
    Tours,
    Workspace,
    construct,
    global_update,
    reset_pheromone,
    walk_ant,
)
from .corridor import corridor_search

#: The run's rules beside the ants' :class:`~.colony.TourRule`: persistence ρ, deposit
#: ``model`` (0 ant-cycle, 1 ant-quantity, 2 ant-density) and ``q`` (eqs. 7-9),
#: ``depositors`` (0 all, 1 iteration-best, 2 best-so-far), the MAX-MIN bounds (``bounded``,
#: ``p_best``, ``branching``, ``reinit_after``; 0 = never), the stop rule's ``patience``
#: (0 = none) and ``target_cost`` (-inf = none), the local search's corridor ``ls_radius``
#: (-1 = off) with what its A* needs (``cell_size``, ``climb_weight``, ``climb_abs``, the
#: grid's unpadded ``shape``), the step cap ``max_steps`` and, once a tour has arrived, the
#: cap ``max(cap_floor, cap_factor * moves of the best tour)`` (no more than ``max_steps``;
#: ``cap_factor`` 0 keeps ``max_steps``; the engine's floor is 0), and whether ants walk
#: ``parallel``.
RunRule = namedtuple("RunRule", "persistence model q depositors bounded p_best branching "
                                "reinit_after patience target_cost ls_radius cell_size "
                                "climb_weight climb_abs shape max_steps cap_floor cap_factor "
                                "parallel")

#: The ants' scratch space, one row per worker thread (see :class:`~.colony.Workspace`), the
#: cheapest tour each worker saw in an iteration (``best_cells`` / ``best_dirs``, its ant in
#: ``best_ant``, -1: none), per ant, its tour's ``lengths`` and the moves it made
#: (``steps``, forward and back), and the edges an ant crossed for the local update
#: (``crossed``, sequential runs only), and the ticket the workers claim ants from
#: (``ticket[0]``; the array is a cache line long, so no other data shares it).
Crew = namedtuple("Crew", "tabu_cells tabu_stamps move_mask cells dirs moves weights "
                          "best_cells best_dirs best_ant lengths steps crossed ticket")

#: What a run carries from one call to the next: the best tour so far (``cells[:length]``)
#: and the counters ``ints`` = (length, best iteration, iterations since improvement, since
#: reinitialisation, next tabu stamp, bounds set, stop code (1 target cost, 2 patience),
#: iterations done, moves made by all ants) and ``floats`` =
#: (best cost, tau_min, tau_max).
Progress = namedtuple("Progress", "cells dirs ints floats")

#: columns of the history rows a run fills
HISTORY = ("best_cost", "iteration_best_cost", "mean_cost", "n_reached", "tau_min", "tau_max")


@njit(cache=True, nogil=True, _nrt=False)
def _walk_share(w, tables, pheromone, rule, tabu_cells, tabu_stamps, move_mask, cells, dirs,
                moves, weights, best_cells, best_dirs, best_ant, lengths, steps, reached, costs,
                cap, stamp, seeds, ticket, guide):
    """Worker ``w``'s ants of an iteration: it claims the next unwalked ant from the shared
    ``ticket[0]`` until none is left, keeping the cheapest of its tours (the first of equal
    costs: a worker's claims come in ant order).

    Ants are claimed one at a time rather than handed out in fixed shares, so a thread that
    another program keeps waiting for a core holds up at most the ant it is walking, and
    the others take the rest.  Each tour depends on its ant's seed alone, so which worker
    walks it changes nothing."""
    ants = seeds.shape[0]  # compiled as walk_ant is: no counts
    ws = Workspace(tabu_cells[w], tabu_stamps[w], move_mask, cells[w], dirs[w], moves[w],
                   weights[w], steps[:0])  # no local update here: nothing to record
    mine = -1
    while True:
        k = fetch_add(ticket, 0, 1)
        if k >= ants:
            break
        n, ok, c, s, _ = walk_ant(tables, pheromone, rule, ws, cap, stamp + k, seeds[k],
                                  guide)
        steps[k] = s
        reached[k] = ok
        costs[k] = c
        lengths[k] = n
        if ok and (mine < 0 or c < costs[mine]):
            mine = k
            for i in range(n):  # no slice copies: they may allocate
                best_cells[w, i] = cells[w, i]
                best_dirs[w, i] = dirs[w, i]
    best_ant[w] = mine


@njit(cache=True, parallel=True)
def _walk_in_parallel(threads, tables, pheromone, rule, tabu_cells, tabu_stamps, move_mask,
                      cells, dirs, moves, weights, best_cells, best_dirs, best_ant, lengths,
                      steps, reached, costs, cap, stamp, seeds, ticket, guide):
    """The ants of one iteration on ``threads`` threads, one :func:`_walk_share` each.

    No ant writes pheromone here (no local update), so each tour depends on its ant's seed
    alone: the same result for any number of threads.  The crew's and tours' arrays arrive
    one by one (numba's parallel loops lose writes to arrays reached through a named tuple),
    and a worker's walk is a call of its own (numba would hoist the ant's scratch arrays
    out of the loop and share them between threads).
    """
    for w in prange(threads):
        _walk_share(w, tables, pheromone, rule, tabu_cells, tabu_stamps, move_mask, cells,
                    dirs, moves, weights, best_cells, best_dirs, best_ant, lengths, steps,
                    reached, costs, cap, stamp, seeds, ticket, guide)


@njit(cache=True, inline="always")
def _block_sum(a, lo, n):
    """numpy's sum of a block of at most 128 values: sequential below 8, else 8 lanes
    added pairwise (the lanes are scalars, not a slice copy: nothing to allocate)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def _pairwise_sum(a, n):
    """numpy's pairwise summation of ``a[:n]`` (``ndarray.sum``), bit for bit: blocks of at
    most 128 summed in 8 lanes, halves (cut at a multiple of 8) added.  Written with an
    explicit stack, as numba cannot load a recursive function from its cache.  (No
    constant argument: numba would compile a version for each literal value.)"""
    lo = n - n  # 0, typed as n
    if n <= 128:
        return _block_sum(a, lo, n)
    node_lo = np.empty(128, np.int64)
    node_n = np.empty(128, np.int64)
    node_stage = np.empty(128, np.int64)
    values = np.empty(128, np.float64)
    top, nv = 1, 0
    node_lo[0], node_n[0], node_stage[0] = lo, n, 0
    while top > 0:
        top -= 1
        a_lo, a_n, stage = node_lo[top], node_n[top], node_stage[top]
        if a_n <= 128:
            values[nv] = _block_sum(a, a_lo, a_n)
            nv += 1
        elif stage == 1:
            nv -= 1
            values[nv - 1] = values[nv - 1] + values[nv]
        else:
            n2 = a_n // 2
            n2 -= n2 % 8
            node_lo[top], node_n[top], node_stage[top] = a_lo, a_n, 1
            node_lo[top + 1], node_n[top + 1], node_stage[top + 1] = a_lo + n2, a_n - n2, 0
            node_lo[top + 2], node_n[top + 2], node_stage[top + 2] = a_lo, n2, 0
            top += 3
    return values[0]


@njit(cache=True)
def _moves_of(tables, cells):
    dirs = np.empty(max(cells.shape[0] - 1, 0), np.int64)
    for i in range(cells.shape[0] - 1):
        step = cells[i + 1] - cells[i]
        for d in range(26):
            if tables.move_offsets[d] == step:
                dirs[i] = d
                break
    return dirs


@njit(cache=True)
def _one_tour(cells, dirs, n, cost):
    return Tours(cells[:n].copy(), dirs[:max(n - 1, 0)].copy(), np.array([0, n], np.int64),
                 np.ones(1, np.bool_), np.array([cost], np.float64))


@njit(cache=True)
def run_colony(tables, pheromone, rule, run, crew, tours, progress, seeds, history, first,
               budget, threads, crossed, corridor, guide):
    """Iterations ``first .. first + len(seeds) - 1`` of a colony run (0-based), ant ``k`` of
    the ``i``-th of them walking with seed ``seeds[i, k]``.

    What a run does is chosen by the types of the last four arguments, so that numba
    compiles only what a run uses (a ``None`` argument prunes its branch before compiling,
    and with it every kernel that only that branch calls):

    - ``crossed`` an array: ants one after another in ant order, every tour kept
      (:func:`~.colony.construct`; for the local update, eq. 6, and "every ant deposits");
      ``None``: ants walk in shares, only each worker's cheapest tour kept.
    - ``threads`` an int: the shares on that many threads (:func:`_walk_in_parallel`);
      ``None``: in this thread, no parallel loop compiled or started.
    - ``corridor`` an int: the corridor local search of that radius on the iteration-best
      (:func:`~.corridor.corridor_search`); ``None``: none.
    - ``guide`` the rule's coarse cost-to-go field (``rule.guide``) of a guided run;
      ``None``: the paper's visibility 1 / d, and the guided branch is not compiled.

    Fills ``history[first + i]`` (columns :data:`HISTORY`) and stops early when the stop
    rule's target cost or patience is met (``progress.ints[6]``), or, with ``budget > 0``,
    at the end of the iteration in which the ants of this call have made ``budget`` moves
    (the caller's measure of a call's length; ``progress.ints[7]`` says how far it got).
    Returns ``(pheromone, tours, progress)``, the state the next call continues from.
    """
    ints, floats = progress.ints, progress.floats
    best_cells, best_dirs = progress.cells, progress.dirs
    moves_before = ints[8]
    for i in range(seeds.shape[0]):
        iteration = first + i
        cap = run.max_steps
        if run.cap_factor > 0.0 and ints[0] > 0:
            cap = min(cap, max(run.cap_floor, int(math.ceil(run.cap_factor * (ints[0] - 1)))))
        stamp = ints[4]
        ants = seeds.shape[1]
        if crossed is None:
            crew.ticket[0] = 0
            workers = 1
            if threads is None:
                _walk_share(0, tables, pheromone, rule, crew.tabu_cells, crew.tabu_stamps,
                            crew.move_mask, crew.cells, crew.dirs, crew.moves, crew.weights,
                            crew.best_cells, crew.best_dirs, crew.best_ant, crew.lengths,
                            crew.steps, tours.reached, tours.costs, cap, stamp, seeds[i],
                            crew.ticket, guide)
            else:
                workers = threads
                _walk_in_parallel(threads, tables, pheromone, rule, crew.tabu_cells,
                                  crew.tabu_stamps, crew.move_mask, crew.cells, crew.dirs,
                                  crew.moves, crew.weights, crew.best_cells, crew.best_dirs,
                                  crew.best_ant, crew.lengths, crew.steps, tours.reached,
                                  tours.costs, cap, stamp, seeds[i], crew.ticket, guide)
            for k in range(ants):
                ints[8] += crew.steps[k]
            cheapest, worker = -1, -1
            for w in range(workers):
                k = crew.best_ant[w]
                if k >= 0 and (cheapest < 0 or tours.costs[k] < tours.costs[cheapest]
                               or (tours.costs[k] == tours.costs[cheapest] and k < cheapest)):
                    cheapest, worker = k, w
            it_cells, it_dirs, it_len = best_cells[:0].copy(), best_dirs[:0].copy(), 0
            if cheapest >= 0:
                w = worker
                it_len = crew.lengths[cheapest]
                it_cells = crew.best_cells[w, :it_len].copy()
                it_dirs = crew.best_dirs[w, :it_len].copy()
        else:
            ws = Workspace(crew.tabu_cells[0], crew.tabu_stamps[0], crew.move_mask,
                           crew.cells[0], crew.dirs[0], crew.moves[0], crew.weights[0],
                           crossed)
            pheromone, tours, cheapest, steps = construct(tables, pheromone, rule, ws, tours,
                                                          cap, stamp, seeds[i], guide)
            ints[8] += steps
            it_cells, it_dirs, it_len = best_cells[:0].copy(), best_dirs[:0].copy(), 0
            if cheapest >= 0:
                a, b = tours.offsets[cheapest], tours.offsets[cheapest + 1]
                it_cells, it_dirs = tours.cells[a:b].copy(), tours.dirs[a:b].copy()
                it_len = b - a
        ints[4] = stamp + ants
        it_cost = tours.costs[cheapest] if cheapest >= 0 else np.inf
        if corridor is not None and cheapest >= 0:
            found, cost = corridor_search(tables, run.shape, it_cells[:it_len], corridor,
                                          run.cell_size, run.climb_weight, run.climb_abs)
            if found.shape[0] > 0 and cost < it_cost:
                it_cells, it_dirs, it_len, it_cost = found, _moves_of(tables, found), \
                    found.shape[0], cost
        # best so far and the MAX-MIN bounds that follow it
        if it_cost < floats[0]:
            if it_len > best_cells.shape[0]:
                best_cells = np.empty(2 * it_len, np.int64)
                best_dirs = np.empty(2 * it_len, np.int64)
            for j in range(it_len):  # loops, not slices: see colony.ensure_row
                best_cells[j] = it_cells[j]
            for j in range(it_len - 1):
                best_dirs[j] = it_dirs[j]
            ints[0], ints[1], ints[2], ints[3] = it_len, iteration + 1, 0, 0
            floats[0] = it_cost
            if run.bounded:
                tau_max = run.q / ((1.0 - run.persistence) * it_cost)
                root = run.p_best ** (1.0 / max(it_len - 1, 1))
                floats[1] = min(tau_max, tau_max * (1.0 - root) / ((run.branching - 1.0) * root))
                floats[2] = tau_max
                ints[5] = 1
        else:
            ints[2] += 1
            ints[3] += 1
        # the global update (eqs. 7-9) with the clamp, then the MAX-MIN reinitialisation
        bounded = ints[5] == 1
        tau_min, tau_max = (floats[1], floats[2]) if bounded else (0.0, np.inf)
        if run.depositors == 0:  # every ant that arrived (their ants walk one by one)
            pheromone = global_update(pheromone, tours, tables.move_costs, run.persistence,
                                      run.model, run.q, bounded, tau_min, tau_max)
        else:
            if run.depositors == 1:
                depositors = _one_tour(it_cells, it_dirs, it_len, it_cost)
            else:
                depositors = _one_tour(best_cells, best_dirs, ints[0], floats[0])
            pheromone = global_update(pheromone, depositors, tables.move_costs,
                                      run.persistence, run.model, run.q, bounded, tau_min,
                                      tau_max)
        if bounded and run.reinit_after > 0 and ints[3] >= run.reinit_after:
            pheromone = reset_pheromone(pheromone, tau_max)
            ints[3] = 0
        # the history row
        n_reached = 0
        finished = np.empty(ants, np.float64)
        for k in range(ants):
            if tours.reached[k]:
                finished[n_reached] = tours.costs[k]
                n_reached += 1
        row = history[iteration]
        row[0] = floats[0]
        row[1] = it_cost
        row[2] = _pairwise_sum(finished, np.int64(n_reached)) / n_reached if n_reached else np.nan
        row[3] = n_reached
        if bounded:
            row[4], row[5] = tau_min, tau_max
        else:
            lo = hi = pheromone.background
            for r in range(pheromone.nrows):
                for d in range(26):
                    t = pheromone.rows[r, d]
                    lo = min(lo, t)
                    hi = max(hi, t)
            row[4], row[5] = lo, hi
        ints[7] = iteration + 1
        if floats[0] <= run.target_cost:
            ints[6] = 1
            break
        if run.patience > 0 and ints[2] >= run.patience:
            ints[6] = 2
            break
        if budget > 0 and ints[8] - moves_before >= budget:
            break
    return pheromone, tours, Progress(best_cells, best_dirs, ints, floats)


def new_progress() -> Progress:
    """A run before its first iteration: no tour, no bounds."""
    return Progress(np.empty(64, np.int64), np.empty(64, np.int64),
                    np.array([0, 0, 0, 0, 1, 0, 0, 0, 0], np.int64),
                    np.array([np.inf, 0.0, np.inf]))



def worker_count(ants: int) -> int:
    """How many workers may walk an iteration's ants: one per thread numba runs in this
    thread (``numba.get_num_threads``), at most one per ant."""
    return max(1, min(int(ants), numba.get_num_threads()))


@contextmanager
def on_threads(threads: int):
    """Run the block with numba's parallel loops on ``threads`` threads (in this thread
    only; as before afterwards), the pool started first.  One thread: nothing changes."""
    if threads <= 1:
        yield
        return
    launch_threads()
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def launch_threads() -> None:
    """Start numba's thread pool (before a parallel :func:`run_colony` is first called).
    A run on one thread never starts it."""
    from numba.np.ufunc.parallel import _launch_threads
    _launch_threads()
