"""The flat grid layout every kernel reads: the query's tables, legality under the corner
rule (over the 26 moves, :data:`antpath._kernels.MOVES`), coordinates and the consistent
lower bound on W."""

from __future__ import annotations

from collections import namedtuple

from numba import njit

from . import MOVES

#: The query's flat tables, read only (:attr:`antpath.problem.Problem.tables`); ``px`` and
#: ``pxy`` are the flat strides of y and z, ``start`` and ``goal`` flat cells.
Tables = namedtuple("Tables", "blocked px pxy start goal move_offsets check_offsets "
                              "check_counts move_costs")


@njit(cache=True, inline="always")
def _legal(blocked, p, d, check_offsets, check_counts):
    for c in range(check_counts[d]):
        if blocked[p + check_offsets[d, c]]:
            return False
    return True


#: the 26 moves (dx, dy, dz) as the kernels read them: the package's one table
_MOVES = MOVES


@njit(cache=True, inline="always")
def _coords(p, px, pxy):
    return p % px, (p // px) % (pxy // px), p // pxy


@njit(cache=True, inline="always")
def _lower_bound(a, b, c, dz, cell_size, climb_weight, climb_abs):
    """Consistent lower bound on W for offsets |a|, |b|, |c| to the goal and climb dz to go."""
    a = abs(a)
    b = abs(b)
    c = abs(c)
    # sort so that a >= b >= c
    if a < b:
        a, b = b, a
    if b < c:
        b, c = c, b
    if a < b:
        a, b = b, a
    octile = 1.7320508075688772 * c + 1.4142135623730951 * (b - c) + (a - b)
    if climb_abs:
        climb = abs(dz)
    else:
        climb = dz if dz > 0 else 0
    return (octile + climb_weight * climb) * cell_size
