"""An independent yardstick for the exact planners, written for the tests.

It shares no code with ``antpath``'s problem tables or kernels: the move rule and the
edge cost are re-derived here from their definitions (26 neighbours; under the strict
corner rule every cell of the box a move spans must be free; W = L + k*h), the graph is
built cell by cell in plain Python and solved with SciPy's Dijkstra.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

DELTAS = [d for d in itertools.product((-1, 0, 1), repeat=3) if d != (0, 0, 0)]


def free(occ: np.ndarray, cell) -> bool:
    return all(0 <= c < s for c, s in zip(cell, occ.shape, strict=True)) and not occ[cell]


def legal(occ: np.ndarray, a, b, corner: str) -> bool:
    """Whether the move a -> b is legal, from the definition of the corner rules."""
    if not (free(occ, a) and free(occ, b)):
        return False
    if max(abs(q - p) for p, q in zip(a, b, strict=True)) != 1:
        return False
    if corner == "loose":
        return True
    box = itertools.product(*[range(min(p, q), max(p, q) + 1) for p, q in zip(a, b, strict=True)])
    return all(free(occ, c) for c in box)


def step_cost(a, b, *, climb_weight: float, climb: str, cell_size: float) -> float:
    d = [q - p for p, q in zip(a, b, strict=True)]
    length = math.sqrt(sum(v * v for v in d))
    h = max(d[2], 0) if climb == "ascent" else abs(d[2])
    return (length + climb_weight * h) * cell_size


def graph(occ: np.ndarray, *, corner: str, climb_weight: float, climb: str,
          cell_size: float = 1.0) -> csr_matrix:
    """Directed move graph over cell ids ``np.ravel_multi_index(cell, occ.shape)``."""
    rows, cols, vals = [], [], []
    for a in itertools.product(*map(range, occ.shape)):
        if occ[a]:
            continue
        for d in DELTAS:
            b = tuple(p + q for p, q in zip(a, d, strict=True))
            if legal(occ, a, b, corner):
                rows.append(np.ravel_multi_index(a, occ.shape))
                cols.append(np.ravel_multi_index(b, occ.shape))
                vals.append(step_cost(a, b, climb_weight=climb_weight, climb=climb,
                                      cell_size=cell_size))
    n = occ.size
    return csr_matrix((vals, (rows, cols)), shape=(n, n))


def distances_from(occ, start, **kw) -> np.ndarray:
    """Exact W from ``start`` to every cell, shaped like ``occ`` (inf if unreachable)."""
    g = graph(occ, **kw)
    d = dijkstra(g, directed=True, indices=int(np.ravel_multi_index(start, occ.shape)))
    return d.reshape(occ.shape)


def distances_to(occ, goal, **kw) -> np.ndarray:
    """Exact W from every cell to ``goal``, shaped like ``occ`` (inf if unreachable)."""
    g = graph(occ, **kw).T.tocsr()
    d = dijkstra(g, directed=True, indices=int(np.ravel_multi_index(goal, occ.shape)))
    out = d.reshape(occ.shape)
    out[occ] = np.inf
    return out
