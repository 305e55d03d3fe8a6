"""The inflation oracle: the distance :mod:`antpath.inflate` documents, computed from its
definition by brute force over every pair of cells, with the nearest point of a box found by
clamping, in rationals so that ties are decided right; it shares no code with the module
(used by test_inflate.py and the command line's clearance tests)."""

import itertools
import math
from fractions import Fraction

import numpy as np


def box_gap_1d(lo1, hi1, lo2, hi2):
    """Distance between intervals [lo1, hi1] and [lo2, hi2] (0 when they overlap)."""
    return max(lo2 - hi1, lo1 - hi2, 0.0)


def oracle_distance_sq(free_cell, occ_cell, cell_size, measure) -> Fraction:
    """Exact squared distance in m² between a free cell (its centre, or its cube) and an
    occupied cube, in rationals so that ties are decided right."""
    cs = Fraction(cell_size)
    total = Fraction(0)
    for f, o in zip(free_cell, occ_cell, strict=True):
        o_lo, o_hi = o * cs, (o + 1) * cs
        if measure == "centre":
            p = (f + Fraction(1, 2)) * cs
            g = Fraction(box_gap_1d(p, p, o_lo, o_hi))
        else:
            g = Fraction(box_gap_1d(f * cs, (f + 1) * cs, o_lo, o_hi))
        total += g * g
    return total


def oracle_distance(free_cell, occ_cell, cell_size, measure):
    """Distance in metres between a free cell (its centre, or its cube) and an occupied cube."""
    return math.sqrt(oracle_distance_sq(free_cell, occ_cell, cell_size, measure))


def oracle_inflate(occ, r, cell_size, measure):
    out = occ.copy()
    occupied = list(zip(*np.nonzero(occ), strict=True))
    for c in itertools.product(*(range(n) for n in occ.shape)):
        if occ[c]:
            continue
        if any(oracle_distance_sq(c, o, cell_size, measure) < Fraction(r) ** 2
               for o in occupied):
            out[c] = True
    return out
