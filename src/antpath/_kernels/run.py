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
from .colony import Tours, Workspace, construct, walk_ant
from .corridor import corridor_search
from .pheromone import global_update, reset_pheromone
from .rules import GO_ON, stop_code, tau_max_of, tau_min_of

#: The run's rules beside the ants' :class:`~.colony.TourRule`: persistence ρ, deposit
#: ``model`` (0 ant-cycle, 1 ant-quantity, 2 ant-density) and ``q`` (eqs. 7-9),
#: ``depositors`` (0 all, 1 iteration-best, 2 best-so-far), the MAX-MIN bounds (``bounded``,
#: ``p_best``, ``branching``, ``reinit_after``; 0 = never), the stop rule's ``patience``
#: (0 = none) and ``target_cost`` (-inf = none), the local search's corridor ``ls_radius``
#: (-1 = off) with what its A* needs (``cell_size``, ``climb_weight``, ``climb_abs``, the
#: grid's unpadded ``shape``), the step cap ``max_steps`` and, once a tour has arrived, the
#: cap ``cap_factor * moves of the best tour`` (no more than ``max_steps``; ``cap_factor``
#: 0 keeps ``max_steps``), and whether ants walk ``parallel``.
RunRule = namedtuple("RunRule", "persistence model q depositors bounded p_best branching "
                                "reinit_after patience target_cost ls_radius cell_size "
                                "climb_weight climb_abs shape max_steps cap_factor parallel")

#: The ants' scratch space, one row per worker thread (see :class:`~.colony.Workspace`), the
#: cheapest tour each worker saw in an iteration (``best_cells`` / ``best_dirs``, its ant in
#: ``best_ant``, -1: none), per ant, its tour's ``lengths`` and the moves it made
#: (``steps``, forward and back), and the edges an ant crossed for the local update
#: (``crossed``, sequential runs only), and the ticket the workers claim ants from
#: (``ticket[0]``; the array is a cache line long, so no other data shares it).
Crew = namedtuple("Crew", "tabu_cells tabu_stamps move_mask cells dirs moves weights "
                          "best_cells best_dirs best_ant lengths steps crossed ticket")

#: What a run carries from one call to the next: the best tour so far (``cells[:length]``,
#: its moves ``dirs``) and its counters, ``ints[SLOT]`` and ``floats[SLOT]`` for the slots
#: named below (module-level ints, so numba compiles them as constants).
RunState = namedtuple("RunState", "cells dirs ints floats")

# the slots of RunState.ints
BEST_LENGTH = 0      #: cells of the best tour so far (0: none yet)
BEST_ITERATION = 1   #: the iteration (1-based) that found it
SINCE_IMPROVED = 2   #: iterations since the best improved (the stop rule's patience)
SINCE_RESET = 3      #: ... since it improved or the pheromone was reset (MAX-MIN restart)
NEXT_STAMP = 4       #: the tabu stamp of the next ant (unique per ant of a run)
BOUNDS_SET = 5       #: 1 once TAU_MIN / TAU_MAX hold MAX-MIN bounds
STOP_CODE = 6        #: why the run stopped: 0 not, else :func:`~.rules.stop_code`'s answer
ITERATIONS_DONE = 7  #: iterations done
MOVES_MADE = 8       #: moves made by all ants, forward and back
# the slots of RunState.floats
BEST_COST = 0        #: W of the best tour so far (inf: none yet)
TAU_MIN = 1          #: the MAX-MIN bounds, once BOUNDS_SET
TAU_MAX = 2

#: columns of the history rows a run fills
HISTORY = ("best_cost", "iteration_best_cost", "mean_cost", "n_reached", "tau_min", "tau_max")


@njit(cache=True, nogil=True, _nrt=False)
def _walk_share(w, tables, pheromone, rule, crew, tours, cap, stamp, seeds, guide):
    """Worker ``w``'s ants of an iteration: it claims the next unwalked ant from the shared
    ``crew.ticket[0]`` until none is left, keeping the cheapest of its tours (the first of
    equal costs: a worker's claims come in ant order) in its row of ``crew.best_cells`` /
    ``best_dirs``, each ant's arrival and cost in ``tours``.

    Ants are claimed one at a time rather than handed out in fixed shares, so a thread that
    another program keeps waiting for a core holds up at most the ant it is walking, and
    the others take the rest.  Each tour depends on its ant's seed alone, so which worker
    walks it changes nothing."""
    ants = seeds.shape[0]  # compiled as walk_ant is: no counts
    best_cells, best_dirs, cells, dirs = crew.best_cells, crew.best_dirs, crew.cells, crew.dirs
    steps, lengths, reached, costs = crew.steps, crew.lengths, tours.reached, tours.costs
    ws = Workspace(crew.tabu_cells[w], crew.tabu_stamps[w], crew.move_mask, cells[w],
                   dirs[w], crew.moves[w], crew.weights[w], steps[:0])  # no local update
    mine = -1
    while True:
        k = fetch_add(crew.ticket, 0, 1)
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
    crew.best_ant[w] = mine


@njit(cache=True, parallel=True)
def _walk_in_parallel(threads, tables, pheromone, rule, crew, tours, cap, stamp, seeds,
                      guide):
    """The ants of one iteration on ``threads`` threads, one :func:`_walk_share` each.

    No ant writes pheromone here (no local update), so each tour depends on its ant's seed
    alone: the same result for any number of threads.  The loop's body only hands the crew
    and the tours on: numba's parallel loops lose writes made through a named tuple in the
    loop itself (numba issue #7135), not those of a function it calls; and a worker's walk
    is a call of its own (numba would hoist the ant's scratch arrays out of the loop and
    share them between threads).
    """
    for w in prange(threads):
        _walk_share(w, tables, pheromone, rule, crew, tours, cap, stamp, seeds, guide)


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


@njit(cache=True, inline="always")
def _step_cap(run, ints):
    """The most moves an ant of this iteration makes: ``run.max_steps``, and once a tour
    has arrived no more than ``run.cap_factor`` times the best tour's moves."""
    cap = run.max_steps
    if run.cap_factor > 0.0 and ints[BEST_LENGTH] > 0:
        cap = min(cap, int(math.ceil(run.cap_factor * (ints[BEST_LENGTH] - 1))))
    return cap


@njit(cache=True, inline="always")
def _walk(tables, pheromone, rule, crew, tours, state, cap, seeds, threads, crossed, guide):
    """One iteration's ants, ant ``k`` with seed ``seeds[k]`` (``threads`` and ``crossed``
    as in :func:`run_colony`), their moves counted in ``state``.

    Returns ``(pheromone, tours, cells, dirs, length, cost)``: the store and the tours (new
    when they grew) and the iteration-best tour (the cheapest ant's, the first of equal
    costs by ant index; ``length`` 0 and ``cost`` inf when no ant arrived).

    Inlined into :func:`run_colony`, as its other steps are: numba prunes the ``None``
    branches after inlining, and a compilation of its own would cost more than the call
    saves."""
    ints = state.ints
    stamp = ints[NEXT_STAMP]
    ants = seeds.shape[0]
    it_cells, it_dirs, it_len = state.cells[:0].copy(), state.dirs[:0].copy(), 0
    if crossed is None:
        crew.ticket[0] = 0
        workers = 1
        if threads is None:
            _walk_share(0, tables, pheromone, rule, crew, tours, cap, stamp, seeds, guide)
        else:
            workers = threads
            _walk_in_parallel(threads, tables, pheromone, rule, crew, tours, cap, stamp,
                              seeds, guide)
        for k in range(ants):
            ints[MOVES_MADE] += crew.steps[k]
        cheapest, worker = -1, -1
        for w in range(workers):
            k = crew.best_ant[w]
            if k >= 0 and (cheapest < 0 or tours.costs[k] < tours.costs[cheapest]
                           or (tours.costs[k] == tours.costs[cheapest] and k < cheapest)):
                cheapest, worker = k, w
        if cheapest >= 0:
            it_len = crew.lengths[cheapest]
            it_cells = crew.best_cells[worker, :it_len].copy()
            it_dirs = crew.best_dirs[worker, :it_len].copy()
    else:
        ws = Workspace(crew.tabu_cells[0], crew.tabu_stamps[0], crew.move_mask,
                       crew.cells[0], crew.dirs[0], crew.moves[0], crew.weights[0], crossed)
        pheromone, tours, cheapest, steps = construct(tables, pheromone, rule, ws, tours, cap,
                                                      stamp, seeds, guide)
        ints[MOVES_MADE] += steps
        if cheapest >= 0:
            a, b = tours.offsets[cheapest], tours.offsets[cheapest + 1]
            it_cells, it_dirs = tours.cells[a:b].copy(), tours.dirs[a:b].copy()
            it_len = b - a
    ints[NEXT_STAMP] = stamp + ants
    it_cost = tours.costs[cheapest] if cheapest >= 0 else np.inf
    return pheromone, tours, it_cells, it_dirs, it_len, it_cost


@njit(cache=True)
def _corridor_improved(tables, run, radius, cells, dirs, length, cost):
    """The iteration-best tour ``cells[:length]`` (moves ``dirs``, cost W ``cost``) or,
    when cheaper, the optimum inside the corridor of ``radius`` cells around it
    (:func:`~.corridor.corridor_search`), as ``(cells, dirs, length, cost)``."""
    found, w = corridor_search(tables, run.shape, cells[:length], radius, run.cell_size,
                               run.climb_weight, run.climb_abs)
    if found.shape[0] > 0 and w < cost:
        return found, _moves_of(tables, found), found.shape[0], w
    return cells, dirs, length, cost


@njit(cache=True, inline="always")
def _keep_best(run, state, iteration, cells, dirs, length, cost):
    """The best tour so far after ``iteration`` (0-based), whose best tour was ``cells`` /
    ``dirs`` (``length`` cells, cost ``cost``), and the MAX-MIN bounds that follow it
    (:func:`~.rules.tau_max_of`, :func:`~.rules.tau_min_of`).  Returns the state (its tour
    arrays new when they grew)."""
    ints, floats = state.ints, state.floats
    best_cells, best_dirs = state.cells, state.dirs
    if cost < floats[BEST_COST]:
        if length > best_cells.shape[0]:
            best_cells = np.empty(2 * length, np.int64)
            best_dirs = np.empty(2 * length, np.int64)
        for j in range(length):  # loops, not slices: see colony.ensure_row
            best_cells[j] = cells[j]
        for j in range(length - 1):
            best_dirs[j] = dirs[j]
        ints[BEST_LENGTH], ints[BEST_ITERATION] = length, iteration + 1
        ints[SINCE_IMPROVED], ints[SINCE_RESET] = 0, 0
        floats[BEST_COST] = cost
        if run.bounded:
            tau_max = tau_max_of(run.q, run.persistence, cost)
            floats[TAU_MIN] = tau_min_of(tau_max, run.p_best, run.branching, length - 1)
            floats[TAU_MAX] = tau_max
            ints[BOUNDS_SET] = 1
    else:
        ints[SINCE_IMPROVED] += 1
        ints[SINCE_RESET] += 1
    return RunState(best_cells, best_dirs, ints, floats)


@njit(cache=True, inline="always")
def _update_pheromone(tables, run, pheromone, tours, state, cells, dirs, length, cost):
    """The global update (eqs. 7-9) by the run's depositors -- every ant that arrived, the
    iteration-best tour ``cells`` / ``dirs`` (``length`` cells, cost ``cost``) or the best
    so far -- with the MAX-MIN clamp, then the MAX-MIN reinitialisation.  Returns the
    pheromone store."""
    ints, floats = state.ints, state.floats
    bounded = ints[BOUNDS_SET] == 1
    tau_min, tau_max = (floats[TAU_MIN], floats[TAU_MAX]) if bounded else (0.0, np.inf)
    if run.depositors == 0:  # every ant that arrived (their ants walk one by one)
        depositors = tours
    elif run.depositors == 1:
        depositors = _one_tour(cells, dirs, length, cost)
    else:
        depositors = _one_tour(state.cells, state.dirs, ints[BEST_LENGTH], floats[BEST_COST])
    pheromone = global_update(pheromone, depositors, tables.move_costs, run.persistence,
                              run.model, run.q, bounded, tau_min, tau_max)
    if bounded and run.reinit_after > 0 and ints[SINCE_RESET] >= run.reinit_after:
        pheromone = reset_pheromone(pheromone, tau_max)
        ints[SINCE_RESET] = 0
    return pheromone


@njit(cache=True, inline="always")
def _record(row, state, pheromone, tours, ants, cost):
    """The history row of an iteration (the columns of :data:`HISTORY`) whose best tour
    cost ``cost``: the pheromone's range is the MAX-MIN bounds once they are set, else the
    smallest and largest value stored."""
    n_reached = 0
    finished = np.empty(ants, np.float64)
    for k in range(ants):
        if tours.reached[k]:
            finished[n_reached] = tours.costs[k]
            n_reached += 1
    row[0] = state.floats[BEST_COST]
    row[1] = cost
    row[2] = _pairwise_sum(finished, np.int64(n_reached)) / n_reached if n_reached else np.nan
    row[3] = n_reached
    if state.ints[BOUNDS_SET] == 1:
        row[4], row[5] = state.floats[TAU_MIN], state.floats[TAU_MAX]
    else:
        lo = hi = pheromone.background
        for r in range(pheromone.nrows):
            for d in range(26):
                t = pheromone.rows[r, d]
                lo = min(lo, t)
                hi = max(hi, t)
        row[4], row[5] = lo, hi


@njit(cache=True)
def run_colony(tables, pheromone, rule, run, crew, tours, state, seeds, history, first,
               budget, threads, crossed, corridor, guide):
    """Iterations ``first .. first + len(seeds) - 1`` of a colony run (0-based), ant ``k`` of
    the ``i``-th of them walking with seed ``seeds[i, k]``: the ants' walk, the local search,
    the best so far and its MAX-MIN bounds, the global update, the history row and the stop
    rule, in turn.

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
    rule's target cost or patience is met (:func:`~.rules.stop_code`, kept in
    ``state.ints[STOP_CODE]``), or, with ``budget > 0``, at the end of the iteration in which
    the ants of this call have made ``budget`` moves (the caller's measure of a call's
    length; ``state.ints[ITERATIONS_DONE]`` says how far it got).  Returns
    ``(pheromone, tours, state)``, the :class:`RunState` the next call continues from.
    """
    ints = state.ints
    moves_before = ints[MOVES_MADE]
    for i in range(seeds.shape[0]):
        iteration = first + i
        cap = _step_cap(run, ints)
        pheromone, tours, cells, dirs, length, cost = _walk(
            tables, pheromone, rule, crew, tours, state, cap, seeds[i], threads, crossed, guide)
        if corridor is not None and length > 0:
            cells, dirs, length, cost = _corridor_improved(tables, run, corridor, cells, dirs,
                                                           length, cost)
        state = _keep_best(run, state, iteration, cells, dirs, length, cost)
        pheromone = _update_pheromone(tables, run, pheromone, tours, state, cells, dirs,
                                      length, cost)
        _record(history[iteration], state, pheromone, tours, seeds.shape[1], cost)
        ints[ITERATIONS_DONE] = iteration + 1
        code = stop_code(state.floats[BEST_COST], ints[SINCE_IMPROVED], run.target_cost,
                         run.patience)
        if code != GO_ON:
            ints[STOP_CODE] = code
            break
        if budget > 0 and ints[MOVES_MADE] - moves_before >= budget:
            break
    return pheromone, tours, state


def new_run_state() -> RunState:
    """A run before its first iteration: no tour, no bounds, the first tabu stamp 1."""
    ints = np.zeros(9, np.int64)
    ints[NEXT_STAMP] = 1
    floats = np.empty(3, np.float64)
    floats[BEST_COST], floats[TAU_MIN], floats[TAU_MAX] = np.inf, 0.0, np.inf
    return RunState(np.empty(64, np.int64), np.empty(64, np.int64), ints, floats)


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
