"""An exact oracle for segments against closed cubes, shared by the smoothing tests.

A segment meets a closed cube iff the slab intervals of the segment parameter intersect,
computed in exact rational arithmetic (``fractions.Fraction``) for every cell near the
segment -- no voxel traversal, so it shares no code with :mod:`antpath.smoothing`.
"""

import itertools
import math
from fractions import Fraction

import numpy as np


def touches(p, q, cell) -> bool:
    """Whether segment p-q (index units, cell centres at integers) meets the closed cube of
    ``cell`` = [c - 1/2, c + 1/2]^3; exact rational slab test."""
    lo, hi = Fraction(0), Fraction(1)
    half = Fraction(1, 2)
    for pi, qi, ci in zip(p, q, cell, strict=True):
        pi, qi = Fraction(pi), Fraction(qi)
        d = qi - pi
        a, b = ci - half, ci + half
        if d == 0:
            if not a <= pi <= b:
                return False
            continue
        t1, t2 = (a - pi) / d, (b - pi) / d
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
        if lo > hi:
            return False
    return True


def cells_touched(p, q):
    lo = [math.floor(min(a, b)) - 1 for a, b in zip(p, q, strict=True)]
    hi = [math.ceil(max(a, b)) + 1 for a, b in zip(p, q, strict=True)]
    return {c for c in itertools.product(*(range(a, b + 1) for a, b in zip(lo, hi,
                                                                            strict=True)))
            if touches(p, q, c)}


def polyline_is_free(occ: np.ndarray, pts_index) -> bool:
    """Every chord of the polyline avoids every occupied closed cube and stays in the grid."""
    for p, q in zip(pts_index[:-1], pts_index[1:], strict=True):
        for c in cells_touched(p, q):
            inside = all(0 <= v < n for v, n in zip(c, occ.shape, strict=True))
            if not inside or occ[c]:
                return False
    return True
