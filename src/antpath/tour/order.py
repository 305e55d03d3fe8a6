"""The visiting order: a closed or open tour over a leg-cost matrix, exact when small.

An open tour, or one that must start at a given node, is solved as a closed tour on the
matrix with one dummy node added (Jonker & Volgenant's transformation):

* open, free ends: the dummy costs 0 to and from every node, so a closed tour through it is
  a Hamiltonian path plus nothing;
* open from ``start``, symmetric: dummy <-> start costs 0, dummy <-> any other node ``M``
  (``M`` larger than any tour): every tour pays exactly one ``M``, and the best one puts
  the dummy between the start and the path's last node;
* open from ``start``, asymmetric: node -> dummy costs 0, dummy -> start 0, dummy -> other
  ``M``, so the best tour leaves the dummy for the start.

Up to :data:`EXACT_MAX_NODES` nodes (dummy included) the tour is Held-Karp's optimum;
beyond that the ant colony's.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import InvalidParameterError
from .colony import TOUR_PRESETS, TourColony
from .heldkarp import HELD_KARP_MAX_NODES, cost_matrix, held_karp
from .ordering import Ordering

__all__ = ["Ordering", "solve_order", "EXACT_MAX_NODES", "METHODS", "check_order_size",
           "max_order_nodes"]

#: graphs up to this many nodes (a dummy for open tours included) are solved exactly
EXACT_MAX_NODES = 15
METHODS = ("auto", "exact", "colony")
#: bytes per node pair of an ordering's n x n arrays (the leg or distance matrix, its copy
#: with the dummy node, the colony's pheromone, heuristic, choice and candidate keys, and
#: the TSPLIB reader's coordinate differences): twelve float64s
_BYTES_PER_PAIR = 96


def max_order_nodes() -> int:
    """The most nodes whose ordering arrays fit in half of this machine's memory."""
    try:
        memory = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        memory = 8 << 30
    return max(2, int((memory / 2 / _BYTES_PER_PAIR) ** 0.5))


def graph_nodes(n: int, *, closed: bool) -> int:
    """Nodes of the graph Held-Karp or the colony orders: ``n``, plus a dummy node for an
    open tour (see the module text)."""
    return n if closed or n == 1 else n + 1


def check_order_size(n: int, *, method: str = "auto", closed: bool = True,
                     what: str = "nodes") -> None:
    """Refuse, before any leg is searched, an ordering this machine or ``method`` cannot
    do: more nodes than :func:`max_order_nodes`, or ``method="exact"`` past Held-Karp's
    :data:`~antpath.tour.heldkarp.HELD_KARP_MAX_NODES` (an open tour counts a dummy node).

    Raises
    ------
    InvalidParameterError
    """
    if method not in METHODS:
        raise InvalidParameterError(f"method must be one of {', '.join(METHODS)}, got "
                                    f"{method!r}")
    top = max_order_nodes()
    if n > top:
        raise InvalidParameterError(
            f"{n} {what} are more than this machine can order: its n x n arrays need "
            f"{_BYTES_PER_PAIR * n * n / 2**30:.1f} GiB, over half the memory (up to {top} "
            f"{what})")
    m = graph_nodes(n, closed=closed)
    if method == "exact" and m > HELD_KARP_MAX_NODES:
        extra = "" if m == n else " (an open tour adds a dummy node)"
        raise InvalidParameterError(
            f"--method exact: Held-Karp takes up to {HELD_KARP_MAX_NODES} nodes, this tour "
            f"has {m}{extra}; use --method auto or colony")


def sequence_cost(costs: np.ndarray, sequence, closed: bool) -> float:
    """The legs of ``sequence`` summed in visiting order."""
    s = [int(v) for v in sequence]
    total = 0.0
    for a, b in zip(s[:-1], s[1:], strict=True):
        total += float(costs[a, b])
    if closed and len(s) > 1:
        total += float(costs[s[-1], s[0]])
    return total


def _with_dummy(d: np.ndarray, start: int | None, symmetric: bool) -> np.ndarray:
    n = d.shape[0]
    big = float(d.max(axis=1).sum()) + 1.0
    out = np.zeros((n + 1, n + 1))
    out[:n, :n] = d
    if start is not None:
        out[n, :n] = big
        out[n, start] = 0.0
        if symmetric:
            out[:n, n] = big
            out[start, n] = 0.0
    return out


def _rotate(cycle: np.ndarray, first: int) -> np.ndarray:
    i = int(np.nonzero(cycle == first)[0][0])
    return np.concatenate([cycle[i:], cycle[:i]])


def solve_order(costs, *, start: int | None = None, closed: bool = True,
                seed: int | None = None, method: str = "auto",
                colony: TourColony | None = None, time_limit: float | None = None,
                callback=None) -> Ordering:
    """Order the nodes of the leg-cost matrix ``costs`` (``costs[a, b]``: a -> b).

    Parameters
    ----------
    start : int, optional
        The node the tour starts at; for a closed tour without one, node 0 is listed first.
    closed : bool
        Return to the start (else the tour ends at whichever node is best).
    method : {"auto", "exact", "colony"}
        ``auto``: Held-Karp up to :data:`EXACT_MAX_NODES` nodes, the colony beyond.
    colony : TourColony, optional
        Default the ``mmas`` preset.
    time_limit : float, optional
        Seconds the colony may run (it stops earlier when it stagnates).

    Examples
    --------
    >>> d = np.array([[0, 1, 2, 1], [1, 0, 1, 2], [2, 1, 0, 1], [1, 2, 1, 0]], float)
    >>> o = solve_order(d)
    >>> o.sequence.tolist(), o.cost, o.method
    ([0, 3, 2, 1], 4.0, 'held_karp')
    >>> o = solve_order(d, start=1, closed=False)
    >>> o.sequence.tolist(), o.cost
    ([1, 0, 3, 2], 3.0)
    """
    t0 = time.perf_counter()
    d = cost_matrix(costs)
    n = d.shape[0]
    check_order_size(n, method=method, closed=closed)
    if start is not None and not 0 <= int(start) < n:
        raise InvalidParameterError(f"start node {start!r} is not in 0..{n - 1}")
    symmetric = bool(np.array_equal(d, d.T))
    if n == 1:
        return Ordering(sequence=np.zeros(1, np.int64), cost=0.0, closed=closed,
                        method="trivial", elapsed_s=time.perf_counter() - t0)
    work = d if closed else _with_dummy(d, start, symmetric)
    m = work.shape[0]
    exact = method == "exact" or (method == "auto" and m <= EXACT_MAX_NODES)
    stats: dict = {"nodes": n, "symmetric": symmetric}
    history: dict = {}
    if exact:
        cycle, _ = held_karp(work)
        used = "held_karp"
    else:
        col = colony or TOUR_PRESETS["mmas"]
        if time_limit is not None:
            col = col.with_stop(time_limit=time_limit)
        r = col.solve(work, seed=seed, callback=callback)
        cycle, used, history = r.sequence, r.method, r.history
        stats.update(r.stats)
    if closed:
        seq = _rotate(cycle, 0 if start is None else int(start))
    else:
        seq = _rotate(cycle, n)[1:]
        if start is not None and seq[0] != start:
            if symmetric and seq[-1] == start:
                seq = seq[::-1].copy()
            else:  # a colony tour that leaves the dummy elsewhere: still a valid order
                seq = _rotate(seq, int(start))
    seq = np.ascontiguousarray(seq, dtype=np.int64)
    return Ordering(sequence=seq, cost=sequence_cost(d, seq, closed), closed=closed,
                    method=used, elapsed_s=time.perf_counter() - t0, stats=stats,
                    history=history)
