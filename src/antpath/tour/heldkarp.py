"""Exact ordering: Held-Karp dynamic programming, and brute force as its yardstick."""

from __future__ import annotations

import itertools
import math

import numpy as np

from .. import _kernels
from ..errors import InvalidParameterError

__all__ = ["HELD_KARP_MAX_NODES", "brute_force", "cost_matrix", "held_karp"]

#: the largest graph Held-Karp solves (2^15 x 15 states, well under a second)
HELD_KARP_MAX_NODES = 16


def cost_matrix(dist) -> np.ndarray:
    """``dist`` as a C-contiguous float64 matrix, checked: square, non-empty, finite and
    non-negative (:class:`~antpath.errors.InvalidParameterError` otherwise)."""
    d = np.ascontiguousarray(dist, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] == 0:
        raise InvalidParameterError(f"a cost matrix must be square and non-empty, got shape "
                                    f"{d.shape}")
    if not np.all(np.isfinite(d)):
        raise InvalidParameterError("a cost matrix must be finite")
    if np.any(d < 0):
        i, j = (int(v) for v in np.argwhere(d < 0)[0])
        raise InvalidParameterError(f"a cost matrix must be non-negative (negative costs are "
                                    f"not supported), got {d[i, j]:g} from {i} to {j}")
    return d


def held_karp(dist) -> tuple[np.ndarray, float]:
    """The optimal closed tour of the cost matrix ``dist`` (``dist[a, b]``: a -> b, which
    may differ from b -> a): ``(tour, cost)`` with ``tour[0] == 0``.

    Examples
    --------
    >>> d = [[0, 1, 9, 1], [1, 0, 1, 9], [9, 1, 0, 1], [1, 9, 1, 0]]
    >>> tour, cost = held_karp(d)
    >>> tour.tolist(), cost
    ([0, 3, 2, 1], 4.0)
    """
    d = cost_matrix(dist)
    if d.shape[0] > HELD_KARP_MAX_NODES:
        raise InvalidParameterError(f"Held-Karp takes up to {HELD_KARP_MAX_NODES} nodes, got "
                                    f"{d.shape[0]}")
    tour, cost = _kernels.held_karp(d)
    return tour, float(cost)


def brute_force(dist) -> tuple[np.ndarray, float]:
    """Every tour tried (node 0 first); plain Python, for tests up to ~9 nodes."""
    d = cost_matrix(dist)
    n = d.shape[0]
    best, best_tour = math.inf, None
    for rest in itertools.permutations(range(1, n)):
        t = (0, *rest)
        c = sum(d[t[i], t[(i + 1) % n]] for i in range(n))
        if c < best:
            best, best_tour = c, t
    return np.array(best_tour, dtype=np.int64), float(best)
