"""The tour kernels: Held-Karp, ant tours on a waypoint graph and their local search.

A waypoint graph (:class:`Graph`) is a dense cost matrix ``dist`` (``dist[a, b]`` the cost of
the leg a -> b, not necessarily ``dist[b, a]``) and candidate lists ``nn`` (row ``a``: the
cities nearest to ``a``, nearest first).  A tour is a permutation of ``0..n-1`` read as a cycle;
``pos[c]`` is the position of city ``c`` in it.  Every function here is ``nogil``, so the
colony runs its ants on several threads, each with its own tours and workspaces.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .rng import _splitmix_next

_INF = np.inf
#: an improvement smaller than this (relative to the edges involved) is rounding, not a move
_EPS = 1e-9

#: A waypoint graph: the cost matrix ``dist``, each city's candidate lists -- ``nn`` the
#: cities nearest from it (``dist[a, c]``), ``nn_in`` those nearest to it (``dist[c, a]``; the
#: same array on a symmetric instance) -- and whether ``dist`` is ``symmetric`` (then a leg's
#: pheromone is its reverse's too).
Graph = namedtuple("Graph", "dist nn nn_in symmetric")

#: The ordering colony's pheromone ``tau``, the visibility ``eta_pow`` (eta**beta) and the
#: weights an ant chooses by, ``choice = tau**alpha * eta_pow`` (paper eq. 4).
Trails = namedtuple("Trails", "tau eta_pow choice")

#: How an ant builds and improves its tour: the greedy share ``q0`` (eq. 5), ``alpha``
#: (eq. 4), the ACS local update ``xi`` and ``tau0`` (eq. 6; ``xi`` 0 turns it off), whether
#: it runs the ``local_search``, the longest segment Or-opt moves (``max_segment``) and
#: whether the local search makes segment exchanges too (``exchange``, the
#: direction-keeping 3-opt move).
AntRule = namedtuple("AntRule", "q0 alpha xi tau0 local_search max_segment exchange")


@njit(cache=True, nogil=True)
def held_karp(dist):
    """The optimal closed tour through every node (Held-Karp dynamic programming).

    ``O(2^n n^2)`` time, ``O(2^n n)`` memory: meant for ``n <= 16``.  Returns
    ``(tour, cost)`` with ``tour[0] == 0``.
    """
    n = dist.shape[0]
    if n == 1:
        return np.zeros(1, np.int64), 0.0
    m = n - 1
    full = 1 << m
    dp = np.full((full, m), _INF)
    parent = np.full((full, m), -1, np.int64)
    for j in range(m):
        dp[1 << j, j] = dist[0, j + 1]
    for mask in range(1, full):
        for j in range(m):
            if not (mask >> j) & 1:
                continue
            c = dp[mask, j]
            if c == _INF:
                continue
            for k in range(m):
                if (mask >> k) & 1:
                    continue
                nm = mask | (1 << k)
                v = c + dist[j + 1, k + 1]
                if v < dp[nm, k]:
                    dp[nm, k] = v
                    parent[nm, k] = j
    best = _INF
    last = 0
    for j in range(m):
        v = dp[full - 1, j] + dist[j + 1, 0]
        if v < best:
            best = v
            last = j
    tour = np.zeros(n, np.int64)
    mask = full - 1
    j = last
    for i in range(n - 1, 0, -1):
        tour[i] = j + 1
        pj = parent[mask, j]
        mask ^= 1 << j
        j = pj
    return tour, best


@njit(cache=True, nogil=True)
def tour_cost(dist, tour):
    """Cost of the closed tour ``tour`` (legs summed in visiting order)."""
    n = tour.shape[0]
    total = 0.0
    for i in range(n):
        total += dist[tour[i], tour[(i + 1) % n]]
    return total


@njit(cache=True, nogil=True)
def nearest_neighbour_tour(dist, first):
    """The greedy tour from ``first``: always on to the nearest unvisited city."""
    n = dist.shape[0]
    tour = np.empty(n, np.int64)
    seen = np.zeros(n, np.uint8)
    tour[0] = first
    seen[first] = 1
    for i in range(1, n):
        a = tour[i - 1]
        best = -1
        bd = _INF
        for c in range(n):
            if not seen[c] and (best < 0 or dist[a, c] < bd):
                best = c
                bd = dist[a, c]
        tour[i] = best
        seen[best] = 1
    return tour


# ------------------------------------------------------------------ construction
@njit(cache=True, nogil=True)
def construct_tour(graph, trails, rule, seed, tour, visited):
    """Build one ant's tour into ``tour`` (pseudo-random proportional rule, paper eqs. 4-5).

    ``trails.choice[a, c] = tau[a, c]**alpha * eta_pow[a, c]`` is precomputed; an ant picks
    among the unvisited cities of its candidate list ``graph.nn[a]`` (greedily with
    probability ``rule.q0``, else by roulette on ``choice``) and, when all of them are
    visited, the unvisited city of highest ``choice``.  With ``rule.xi > 0`` each crossed
    edge gets the ACS local update (eq. 6) ``tau <- (1 - xi) tau + xi tau0`` at once, and
    its ``choice`` entry follows; that writes shared arrays, so such ants must run one after
    the other.
    """
    nn, symmetric = graph.nn, graph.symmetric
    choice, tau, eta_pow = trails.choice, trails.tau, trails.eta_pow
    q0, alpha, xi, tau0 = rule.q0, rule.alpha, rule.xi, rule.tau0
    n = choice.shape[0]
    k = nn.shape[1]
    visited[:] = 0
    state, r = _splitmix_next(np.uint64(seed))
    cur = min(int(r * n), n - 1)
    tour[0] = cur
    visited[cur] = 1
    for step in range(1, n):
        nxt = -1
        state, r = _splitmix_next(state)
        if r < q0:
            best = -1.0
            for j in range(k):
                c = nn[cur, j]
                if not visited[c] and choice[cur, c] > best:
                    best = choice[cur, c]
                    nxt = c
        else:
            total = 0.0
            for j in range(k):
                c = nn[cur, j]
                if not visited[c]:
                    total += choice[cur, c]
            if total > 0.0:
                state, r = _splitmix_next(state)
                target = r * total
                acc = 0.0
                for j in range(k):
                    c = nn[cur, j]
                    if not visited[c]:
                        acc += choice[cur, c]
                        nxt = c
                        if acc >= target:
                            break
        if nxt < 0:  # every candidate visited (or all weights zero): best of the rest
            best = -1.0
            for c in range(n):
                if not visited[c] and choice[cur, c] > best:
                    best = choice[cur, c]
                    nxt = c
        if xi > 0.0:
            t = (1.0 - xi) * tau[cur, nxt] + xi * tau0
            tau[cur, nxt] = t
            choice[cur, nxt] = t ** alpha * eta_pow[cur, nxt]
            if symmetric:
                tau[nxt, cur] = t
                choice[nxt, cur] = choice[cur, nxt]
        tour[step] = nxt
        visited[nxt] = 1
        cur = nxt
    if xi > 0.0:  # the closing edge
        first = tour[0]
        t = (1.0 - xi) * tau[cur, first] + xi * tau0
        tau[cur, first] = t
        choice[cur, first] = t ** alpha * eta_pow[cur, first]
        if symmetric:
            tau[first, cur] = t
            choice[first, cur] = choice[cur, first]


# ------------------------------------------------------------------ local search
@njit(cache=True, nogil=True, inline="always")
def _reverse(tour, pos, i, j, n):
    """Reverse the tour between positions i and j (forward, circular); the shorter side is
    reversed, which on a symmetric instance is the same cycle."""
    length = (j - i) % n + 1
    if 2 * length > n:
        i, j = (j + 1) % n, (i - 1 + n) % n
        length = n - length
    for _ in range(length // 2):
        a = tour[i]
        b = tour[j]
        tour[i] = b
        pos[b] = i
        tour[j] = a
        pos[a] = j
        i = (i + 1) % n
        j = (j - 1 + n) % n


@njit(cache=True, nogil=True)
def _two_opt(dist, nn, tour, pos, dlb):
    """2-opt with candidate lists and don't-look bits (symmetric instances only)."""
    n = tour.shape[0]
    k = nn.shape[1]
    changed = False
    improved = True
    while improved:
        improved = False
        for a in range(n):
            if dlb[a]:
                continue
            found = False
            pa = pos[a]
            sa = tour[(pa + 1) % n]
            pra = tour[(pa - 1 + n) % n]
            d_as = dist[a, sa]
            d_pa = dist[pra, a]
            c = -1
            for j in range(k):  # new edges (a, c) and (sa, sc)
                c = nn[a, j]
                dac = dist[a, c]
                if dac >= d_as:
                    break
                sc = tour[(pos[c] + 1) % n]
                if c == sa or sc == a:
                    continue
                gain = d_as + dist[c, sc] - dac - dist[sa, sc]
                if gain > _EPS * (d_as + 1.0):
                    _reverse(tour, pos, pos[sa], pos[c], n)
                    dlb[sa] = 0
                    dlb[sc] = 0
                    found = True
                    break
            if not found:
                for j in range(k):  # new edges (c, a) and (prc, pra)
                    c = nn[a, j]
                    dac = dist[a, c]
                    if dac >= d_pa:
                        break
                    prc = tour[(pos[c] - 1 + n) % n]
                    if c == pra or prc == a:
                        continue
                    gain = d_pa + dist[prc, c] - dac - dist[pra, prc]
                    if gain > _EPS * (d_pa + 1.0):
                        _reverse(tour, pos, pa, pos[prc], n)
                        dlb[pra] = 0
                        dlb[prc] = 0
                        found = True
                        break
            if found:
                dlb[a] = 0
                dlb[c] = 0
                improved = True
                changed = True
            else:
                dlb[a] = 1
    return changed


@njit(cache=True, nogil=True, inline="always")
def _in_segment(pos, x, p, length, n):
    return (pos[x] - p + n) % n < length


@njit(cache=True, nogil=True)
def _move_segment(tour, pos, tmp, p, length, x, reverse, n):
    """Move the segment of ``length`` cities at position ``p`` to just after city ``x``
    (reversed if asked); O(n), moves are rare beside the evaluations."""
    m = 0
    i = (p + length) % n
    for _ in range(n - length):
        c = tour[i]
        tmp[m] = c
        m += 1
        if c == x:
            for s in range(length):
                q = p + (length - 1 - s if reverse else s)
                tmp[m] = tour[q % n]
                m += 1
        i = (i + 1) % n
    for i in range(n):
        tour[i] = tmp[i]
        pos[tmp[i]] = i


@njit(cache=True, nogil=True)
def _or_opt(dist, nn, nn_in, tour, pos, dlb, tmp, max_segment, allow_reverse, lists):
    """Or-opt: move a segment of 1..``max_segment`` cities elsewhere, as it is or reversed.

    The move keeps the direction of every other leg, so on an asymmetric instance it is the
    direction-keeping 3-opt move (segment insertion); the reversed insertion counts the
    segment's reversed inner legs, so it is exact there too.  The places tried are next to
    the segment ends' candidates: ``nn`` and, with ``lists`` 2, ``nn_in`` too (the cities
    nearest *to* an end, for the new legs into it).
    """
    n = tour.shape[0]
    k = nn.shape[1]
    changed = False
    improved = True
    while improved:
        improved = False
        for a in range(n):
            if dlb[a]:
                continue
            found = False
            for length in range(1, max_segment + 1):
                if length + 3 > n:
                    break
                p = pos[a]
                s1 = a
                sl = tour[(p + length - 1) % n]
                prev = tour[(p - 1 + n) % n]
                nxt = tour[(p + length) % n]
                removed = dist[prev, s1] + dist[sl, nxt] - dist[prev, nxt]
                if removed <= _EPS:
                    continue
                inner = 0.0  # reversed inner legs minus forward ones
                if allow_reverse:
                    for s in range(length - 1):
                        u = tour[(p + s) % n]
                        v = tour[(p + s + 1) % n]
                        inner += dist[v, u] - dist[u, v]
                best_gain = _EPS * (removed + 1.0)
                best_x = -1
                best_rev = False
                for end in range(2):
                    e = s1 if end == 0 else sl
                    for j in range(lists * k):
                        c = nn[e, j] if j < k else nn_in[e, j - k]
                        if _in_segment(pos, c, p, length, n):
                            continue
                        sc = tour[(pos[c] + 1) % n]
                        pc = tour[(pos[c] - 1 + n) % n]
                        # insert between (c, sc): c -> e ...
                        if not _in_segment(pos, sc, p, length, n):
                            if end == 0:
                                add = dist[c, s1] + dist[sl, sc] - dist[c, sc]
                                if removed - add > best_gain:
                                    best_gain, best_x, best_rev = removed - add, c, False
                            elif allow_reverse:
                                add = dist[c, sl] + dist[s1, sc] - dist[c, sc] + inner
                                if removed - add > best_gain:
                                    best_gain, best_x, best_rev = removed - add, c, True
                        # insert between (pc, c): ... e -> c
                        if not _in_segment(pos, pc, p, length, n):
                            if end == 1:
                                add = dist[pc, s1] + dist[sl, c] - dist[pc, c]
                                if removed - add > best_gain:
                                    best_gain, best_x, best_rev = removed - add, pc, False
                            elif allow_reverse:
                                add = dist[pc, sl] + dist[s1, c] - dist[pc, c] + inner
                                if removed - add > best_gain:
                                    best_gain, best_x, best_rev = removed - add, pc, True
                if best_x >= 0:
                    sx = tour[(pos[best_x] + 1) % n]
                    _move_segment(tour, pos, tmp, p, length, best_x, best_rev, n)
                    for c in (prev, nxt, s1, sl, best_x, sx):
                        dlb[c] = 0
                    found = True
                    break
            if found:
                improved = True
                changed = True
            else:
                dlb[a] = 1
    return changed


@njit(cache=True, nogil=True)
def _exchange(tour, pos, tmp, p, l1, l2, n):
    """Exchange the adjacent segments of ``l1`` cities at position ``p`` and the ``l2``
    after them, each kept in its direction; O(l1 + l2)."""
    for s in range(l2):
        tmp[s] = tour[(p + l1 + s) % n]
    for s in range(l1):
        tmp[l2 + s] = tour[(p + s) % n]
    for s in range(l1 + l2):
        q = (p + s) % n
        tour[q] = tmp[s]
        pos[tmp[s]] = q


@njit(cache=True, nogil=True)
def _segment_exchange(dist, nn, tour, pos, dlb, tmp):
    """The pure 3-opt move that reverses nothing (Lin & Kernighan's "a'"), with candidate
    lists and don't-look bits; exact on asymmetric instances.

    Three legs ``x1 -> y1``, ``x2 -> y2``, ``x3 -> y3`` (in tour order) cut the tour into
    ``A = y1..x2``, ``B = y2..x3``, ``C = y3..x1``; the move joins ``x1 -> y2``,
    ``x3 -> y1`` and ``x2 -> y3``, so the tour reads ``A C B``: the two segments change
    places.  From each city ``x1``, ``y2`` is one of its candidates and ``y3`` one of
    ``x2``'s, both partial gains positive (Lin & Kernighan's gain criterion: every
    improving move has a rotation of its three legs that passes it, so with full candidate
    lists none is missed).  The best move found from ``x1`` is made; the two shorter
    segments are the ones rewritten.
    """
    n = tour.shape[0]
    k = nn.shape[1]
    changed = False
    improved = True
    while improved:
        improved = False
        for x1 in range(n):
            if dlb[x1]:
                continue
            p1 = pos[x1]
            y1 = tour[(p1 + 1) % n]
            d1 = dist[x1, y1]
            best_gain = _EPS * (d1 + 1.0)
            best2 = -1
            best3 = -1
            for i in range(k):
                y2 = nn[x1, i]
                g1 = d1 - dist[x1, y2]
                if g1 <= 0.0 or y2 == y1:
                    continue
                o2 = (pos[y2] - p1 - 1 + n) % n  # offsets from y1: A is [0, o2)
                x2 = tour[(pos[y2] - 1 + n) % n]
                g1 += dist[x2, y2]
                for j in range(k):
                    y3 = nn[x2, j]
                    o3 = (pos[y3] - p1 - 1 + n) % n  # B is [o2, o3), C is [o3, n)
                    if o3 <= o2:
                        continue
                    g2 = g1 - dist[x2, y3]
                    if g2 <= 0.0:
                        continue
                    x3 = tour[(pos[y3] - 1 + n) % n]
                    gain = g2 + dist[x3, y3] - dist[x3, y1]
                    if gain > best_gain:
                        best_gain, best2, best3 = gain, y2, y3
            if best2 < 0:
                dlb[x1] = 1
                continue
            p_a = (p1 + 1) % n
            p_b, p_c = pos[best2], pos[best3]
            x2 = tour[(p_b - 1 + n) % n]
            x3 = tour[(p_c - 1 + n) % n]
            la = (p_b - p_a + n) % n
            lb = (p_c - p_b + n) % n
            lc = n - la - lb
            if lc >= la and lc >= lb:    # A B -> B A
                _exchange(tour, pos, tmp, p_a, la, lb, n)
            elif la >= lb:               # B C -> C B
                _exchange(tour, pos, tmp, p_b, lb, lc, n)
            else:                        # C A -> A C
                _exchange(tour, pos, tmp, p_c, lc, la, n)
            for c in (x1, y1, x2, best2, x3, best3):
                dlb[c] = 0
            improved = True
            changed = True
    return changed


#: the neighbourhoods :func:`local_search` runs, in turn
_TWO_OPT, _OR_OPT, _EXCHANGE = 0, 1, 2


@njit(cache=True, nogil=True)
def local_search(dist, nn, nn_in, tour, pos, dlb, tmp, symmetric, max_segment, exchange):
    """Improve ``tour`` in place to a local optimum of every neighbourhood it runs; returns
    the tour's cost.

    The neighbourhoods: 2-opt (symmetric instances only: it reverses a segment), Or-opt
    (segments of 1..``max_segment`` cities moved, as they are or reversed, reversed inner
    legs counted exactly) and, with ``exchange``, the segment exchange (the
    direction-keeping 3-opt move, :func:`_segment_exchange`).  They run in turn, each from
    fresh don't-look bits, until every one in a row has found nothing.  ``nn`` and
    ``nn_in`` are the candidate lists of :class:`Graph` (the new legs 2-opt and the
    exchange try leave a city, so they take ``nn``; Or-opt takes both).
    """
    n = tour.shape[0]
    if n < 5:
        return tour_cost(dist, tour)
    for i in range(n):
        pos[tour[i]] = i
    kinds = np.empty(3, np.int64)
    m = 0
    if symmetric:
        kinds[m] = _TWO_OPT
        m += 1
    kinds[m] = _OR_OPT
    m += 1
    if exchange:
        kinds[m] = _EXCHANGE
        m += 1
    quiet = 0  # neighbourhoods in a row that found nothing (one that moved counts itself)
    i = 0
    while quiet < m:
        dlb[:] = 0
        kind = kinds[i]
        if kind == _TWO_OPT:
            moved = _two_opt(dist, nn, tour, pos, dlb)
        elif kind == _OR_OPT:
            moved = _or_opt(dist, nn, nn_in, tour, pos, dlb, tmp, max_segment, True,
                            1 if symmetric else 2)
        else:
            moved = _segment_exchange(dist, nn, tour, pos, dlb, tmp)
        quiet = 1 if moved else quiet + 1
        i = (i + 1) % m
    return tour_cost(dist, tour)


@njit(cache=True, nogil=True)
def run_ants(graph, trails, rule, seeds, tours, costs):
    """Construct (and, with ``rule.local_search``, locally improve) one tour per row of
    ``tours``, ant ``a`` with seed ``seeds[a]``; their costs into ``costs``.

    A thread runs this over its share of the ants; each ant's tour depends on its seed alone.
    """
    dist, nn, nn_in, symmetric = graph
    n = dist.shape[0]
    visited = np.zeros(n, np.uint8)
    pos = np.empty(n, np.int64)
    dlb = np.zeros(n, np.uint8)
    tmp = np.empty(n, np.int64)
    for a in range(tours.shape[0]):
        construct_tour(graph, trails, rule, seeds[a], tours[a], visited)
        if rule.local_search:
            costs[a] = local_search(dist, nn, nn_in, tours[a], pos, dlb, tmp, symmetric,
                                    rule.max_segment, rule.exchange)
        else:
            costs[a] = tour_cost(dist, tours[a])


@njit(cache=True, nogil=True)
def deposit_tour(tau, tour, amount, symmetric):
    """Add ``amount`` to the pheromone of every leg of ``tour`` (paper eq. 8)."""
    n = tour.shape[0]
    for i in range(n):
        a = tour[i]
        b = tour[(i + 1) % n]
        tau[a, b] += amount
        if symmetric:
            tau[b, a] += amount
