"""Independent check of a returned path.

Written in plain Python with no shared code path with the kernels: it re-derives the move
rule and the cost from the problem's grid and cost model alone.
"""

from __future__ import annotations

import math

import numpy as np

from .problem import Problem

__all__ = ["validate_path", "PathInvalid"]


class PathInvalid(AssertionError):
    """A path breaks one of the rules of its problem (a planner bug, never bad input)."""


def _box(a, b):
    """All cells of the axis-aligned box spanned by cells a and b (both included)."""
    ranges = [range(min(p, q), max(p, q) + 1) for p, q in zip(a, b, strict=True)]
    return [(x, y, z) for x in ranges[0] for y in ranges[1] for z in ranges[2]]


def validate_path(problem: Problem, path, reported_cost: float | None = None, *,
                  rel_tol: float = 1e-9) -> float:
    """Check a path against its problem and return its recomputed cost W.

    Checks: it starts at the start and ends at the goal; each step moves to one of the 26
    neighbours; no cell of the path is occupied or outside the grid; under
    ``corner="strict"`` every cell of each step's bounding box is free; and, when
    ``reported_cost`` is given, it is finite and equals the recomputed W within
    ``rel_tol``.

    Raises
    ------
    PathInvalid
        Naming the first rule that is broken and where.
    """
    arr = np.asarray(path)
    if arr.size % 3:
        raise PathInvalid(f"a path is a list of (x, y, z) cells, got shape {arr.shape}")
    arr = arr.reshape(-1, 3)
    if arr.dtype.kind not in "iu":
        if arr.dtype.kind not in "fb" or not np.all(np.isfinite(arr.astype(float))) \
                or np.any(arr != np.round(arr)) or arr.dtype.kind == "b":
            raise PathInvalid("path cells must be whole-number indices")
    cells = [tuple(int(v) for v in c) for c in arr]
    if not cells:
        raise PathInvalid("empty path")
    if cells[0] != tuple(problem.start):
        raise PathInvalid(f"path starts at {cells[0]}, not at the start {problem.start}")
    if cells[-1] != tuple(problem.goal):
        raise PathInvalid(f"path ends at {cells[-1]}, not at the goal {problem.goal}")
    occ = problem.grid.occupancy
    shape = occ.shape

    def free(c):
        return all(0 <= v < s for v, s in zip(c, shape, strict=True)) and not occ[c]

    cs = problem.grid.cell_size
    k = problem.cost.climb_weight
    total = 0.0
    for i, c in enumerate(cells):
        if not free(c):
            raise PathInvalid(f"step {i}: cell {c} is occupied or outside the grid")
        if i == 0:
            continue
        p = cells[i - 1]
        d = [b - a for a, b in zip(p, c, strict=True)]
        if max(abs(v) for v in d) != 1:
            raise PathInvalid(f"step {i}: {p} -> {c} is not a move to one of 26 neighbours")
        if problem.corner == "strict":
            for b in _box(p, c):
                if not free(b):
                    raise PathInvalid(f"step {i}: {p} -> {c} cuts the occupied cell {b}")
        length = math.sqrt(sum(v * v for v in d)) * cs
        dz = d[2]
        climb = (max(dz, 0) if problem.cost.climb == "ascent" else abs(dz)) * cs
        total += length + k * climb
    if not math.isfinite(total):
        raise PathInvalid(f"the recomputed cost {total!r} is not finite")
    if reported_cost is not None and not math.isfinite(reported_cost):
        raise PathInvalid(f"reported cost {reported_cost!r} is not finite")
    if reported_cost is not None and not math.isclose(total, reported_cost, rel_tol=rel_tol,
                                                      abs_tol=1e-9):
        raise PathInvalid(f"reported cost {reported_cost!r} != recomputed cost {total!r}")
    return total
