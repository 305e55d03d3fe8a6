"""A lazy binary min-heap in three parallel arrays (f, g, node), for the exact searches."""

from __future__ import annotations

import numpy as np
from numba import njit


# A lazy binary min-heap keyed on (f, -g): among equal f, deeper nodes come first,
# which on grids with many ties cuts A* expansions sharply without losing optimality.
@njit(cache=True, inline="always")
def _less(hf, hg, i, j):
    return hf[i] < hf[j] or (hf[i] == hf[j] and hg[i] > hg[j])


@njit(cache=True, inline="always")
def _swap(hf, hg, hn, i, j):
    hf[i], hf[j] = hf[j], hf[i]
    hg[i], hg[j] = hg[j], hg[i]
    hn[i], hn[j] = hn[j], hn[i]


@njit(cache=True, inline="always")
def _grow(a, size):
    out = np.empty(a.shape[0] * 2, a.dtype)
    out[:size] = a[:size]
    return out


@njit(cache=True, inline="always")
def _sift_up(hf, hg, hn, i):
    while i > 0:
        parent = (i - 1) >> 1
        if _less(hf, hg, i, parent):
            _swap(hf, hg, hn, i, parent)
            i = parent
        else:
            break


@njit(cache=True, inline="always")
def _sift_down(hf, hg, hn, size):
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        right = left + 1
        if right < size and _less(hf, hg, right, left):
            best = right
        if _less(hf, hg, best, i):
            _swap(hf, hg, hn, i, best)
            i = best
        else:
            break


# The heap is three parallel arrays (f, g, node) grown by doubling in the search loop itself;
# pushes and pops are inlined sifts, which keeps the arrays out of function returns.
