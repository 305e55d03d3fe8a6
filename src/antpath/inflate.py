"""UAV size: grow obstacles by a clearance so that a point-sized planner keeps a real UAV safe.

The paper calls this the "boundary problem": it plans for a point, a real UAV has a radius.
:func:`inflate` marks as occupied every free cell that lies too close to an original obstacle,
so any planner that stays in free cells keeps the clearance.

The distance guaranteed
-----------------------
Obstacles are the closed cubes of the occupied cells.  Two measures are offered:

``measure="centre"`` (default)
    the Euclidean distance from the free cell's **centre** to the nearest point of any
    originally occupied cube.  After ``inflate(grid, r)`` every free cell centre is at least
    ``r`` from every originally occupied cube (a cell is blocked iff that distance is < r).
``measure="cell"``
    the Euclidean distance between the free cell's whole cube and the nearest occupied cube.
    After inflating, *every point* of every free cell is at least ``r`` from every originally
    occupied cube, so any segment that stays inside free cells (strict-corner moves,
    :func:`antpath.smoothing.shortcut` segments) keeps the clearance along its whole length.

With ``"centre"`` a point elsewhere inside a free cell is at least ``r - (sqrt(3)/2)·cell_size``
from obstacles; choose ``"cell"`` (or add that much margin) to guarantee the clearance along
the path and not just at the cell centres.  The outside of the grid is not an obstacle.

Both distances are separable sums over the axes of a per-axis gap (in cells, for an offset of
``k`` cells: ``centre`` gap ``k - 1/2``, ``cell`` gap ``k - 1``, zero for ``k = 0``), so the
exact squared distance transform is three 1D min-convolutions -- an exact Euclidean distance
transform to the cubes, where a centre-to-centre EDT (``scipy.ndimage``) would only approximate
it.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .errors import InvalidParameterError, InvalidProblemError
from .grid import VoxelGrid

__all__ = ["MEASURES", "blocks_no_cell", "check_endpoints_clear", "clearance_sq_cells",
           "distance_to_obstacles", "inflate"]

MEASURES = ("centre", "cell")


def _gap(k: np.ndarray | int, measure: str):
    """Per-axis gap in cells between a cell and one ``k`` cells away (k >= 0)."""
    k = np.asarray(k, dtype=float)
    if measure == "centre":
        return np.where(k > 0, k - 0.5, 0.0)
    return np.maximum(k - 1.0, 0.0)


def _check_measure(measure: str) -> None:
    if measure not in MEASURES:
        raise InvalidParameterError(
            f"clearance measure must be one of {', '.join(MEASURES)}, got {measure!r}")


def _check(radius: float, margin: float, measure: str) -> float:
    for name, v in (("radius", radius), ("margin", margin)):
        v = float(v)
        if not math.isfinite(v) or v < 0:
            raise InvalidParameterError(f"{name} must be a finite number >= 0 m, got {v!r}")
    _check_measure(measure)
    clearance = float(radius) + float(margin)
    if not math.isfinite(clearance):
        raise InvalidParameterError(f"the clearance radius {float(radius):g} m + margin "
                                    f"{float(margin):g} m overflows; it must be a finite "
                                    f"number of metres")
    return clearance


def _blocked(d2: np.ndarray, clearance: float, cell_size: float) -> np.ndarray:
    """Exactly ``sqrt(d2) · cell_size < clearance``, without rounding at a tie.

    ``d2`` holds exact squared distances in cell units (sums of squares of whole or half
    cells, so ``4 · d2`` is a whole number).  Comparing rounded square roots -- or rounded
    squares -- can fall on the wrong side when the distance equals the clearance to the last
    bit (``clearance = sqrt(0.5)`` m against a cell ``sqrt(1/2)`` m away); instead the
    threshold ``4 · clearance² / cell_size²`` is computed in exact rationals and the whole
    numbers ``4 · d2`` are compared with it.
    """
    quarter_limit = 4 * Fraction(clearance) ** 2 / Fraction(cell_size) ** 2
    # 4·d2 < limit  <=>  4·d2 <= ceil(limit) - 1, for the whole number 4·d2
    most = math.ceil(quarter_limit) - 1
    finite = np.isfinite(d2)
    if most >= 2**53:  # beyond every distance a grid can hold: all found obstacles block
        return finite
    return finite & (4.0 * d2 <= float(most))


def clearance_sq_cells(occupancy, *, reach: int, measure: str = "centre") -> np.ndarray:
    """Exact squared distance (in cell units²) from each cell to the nearest occupied cube.

    Only offsets of up to ``reach`` cells per axis are searched: values larger than
    ``gap(reach + 1)²`` are reported as ``inf``.  Occupied cells get 0.

    Parameters
    ----------
    occupancy : ndarray of bool, shape (nx, ny, nz)
    reach : int
        Largest per-axis offset that can matter (``ceil(r / cell_size + 1)`` suffices).
    measure : {"centre", "cell"}
        See the module docstring.
    """
    occ = np.asarray(occupancy, dtype=bool)
    f = np.where(occ, 0.0, np.inf)
    for axis in range(3):
        n = f.shape[axis]
        out = f.copy()
        for k in range(1, min(reach, n - 1) + 1):
            g = float(_gap(k, measure)) ** 2
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis] = slice(0, n - k)
            hi[axis] = slice(k, n)
            lo_t, hi_t = tuple(lo), tuple(hi)
            # min-plus convolution with the separable kernel gap(|k|)^2, both directions
            np.minimum(out[lo_t], f[hi_t] + g, out=out[lo_t])
            np.minimum(out[hi_t], f[lo_t] + g, out=out[hi_t])
        f = out
    return f


def inflate(grid: VoxelGrid, radius: float, *, margin: float = 0.0,
            measure: str = "centre") -> VoxelGrid:
    """A new grid whose obstacles are grown by the clearance ``radius + margin`` (metres).

    A free cell becomes occupied iff its distance (``measure``, see the module docstring) to
    some originally occupied cube is strictly less than the clearance; so afterwards every
    free cell is at least the clearance away from every original obstacle.

    Parameters
    ----------
    grid : VoxelGrid
        The map; not modified.
    radius : float
        UAV radius in metres (>= 0).
    margin : float, default 0
        Extra safety margin in metres (>= 0).
    measure : {"centre", "cell"}, default "centre"

    Returns
    -------
    VoxelGrid
        Same shape, cell size, origin and name; ``grid`` itself when the clearance is 0.

    Examples
    --------
    >>> occ = np.zeros((5, 1, 1), bool); occ[2] = True
    >>> inflate(VoxelGrid(occ), 0.5).occupancy[:, 0, 0].astype(int).tolist()
    [0, 0, 1, 0, 0]
    >>> inflate(VoxelGrid(occ), 0.6).occupancy[:, 0, 0].astype(int).tolist()
    [0, 1, 1, 1, 0]
    """
    clearance = _check(radius, margin, measure)
    if clearance == 0 or grid.n_occupied == 0:
        return grid
    r_cells = clearance / grid.cell_size
    # offsets beyond the grid cannot matter, so a huge clearance needs no huge reach
    longest = max(grid.shape)
    reach = longest if not r_cells < longest else int(math.ceil(r_cells + 1.0))
    d2 = clearance_sq_cells(grid.occupancy, reach=reach, measure=measure)
    return grid.with_occupancy(grid.occupancy | _blocked(d2, clearance, grid.cell_size))


def distance_to_obstacles(grid: VoxelGrid, cell, *, measure: str = "centre") -> float:
    """Exact distance in metres from ``cell`` to the nearest occupied cube (``inf`` if none).

    Computed directly over all occupied cells (independent of :func:`clearance_sq_cells`);
    used for error messages and tests.
    """
    _check_measure(measure)
    occ = np.argwhere(grid.occupancy)
    if occ.size == 0:
        return math.inf
    k = np.abs(occ - np.asarray(cell, dtype=np.int64).reshape(1, 3))
    gaps = _gap(k, measure)
    return float(np.sqrt((gaps * gaps).sum(axis=1).min())) * grid.cell_size


def blocks_no_cell(grid: VoxelGrid, clearance: float, *, measure: str = "centre") -> bool:
    """Whether a clearance is too small to block any cell: under ``"centre"`` a free cell's
    centre is at least half a cell from every other cube, so a clearance of half a cell or
    less blocks nothing (no guarantee between centres, see the module docstring)."""
    return measure == "centre" and 0 < clearance <= grid.cell_size / 2


def check_endpoints_clear(grid: VoxelGrid, inflated: VoxelGrid, endpoints, *, radius: float,
                          margin: float = 0.0, measure: str = "centre") -> None:
    """Refuse an endpoint that is free in ``grid`` but inside the inflated zone.

    Parameters
    ----------
    grid, inflated : VoxelGrid
        The map before and after :func:`inflate` ``(grid, radius, margin=, measure=)``.
    endpoints : mapping of str to cell
        E.g. ``{"start": (0, 0, 0), "goal": (4, 0, 0)}``, in the order they are checked.

    Raises
    ------
    InvalidProblemError
        Naming the first blocked endpoint, its distance to the nearest obstacle and the
        clearance.  Endpoints outside the grid or in an original obstacle are left to
        :class:`antpath.problem.Problem`, which names them as such.
    """
    clearance = radius + margin
    for what, cell in endpoints.items():
        c = tuple(int(v) for v in cell)
        if grid.contains(c) and not grid.occupancy[c] and inflated.occupancy[c]:
            d = distance_to_obstacles(grid, c, measure=measure)
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} is inside the inflated zone: its "
                f"{measure} is {d:.3f} m from the nearest obstacle, less than the clearance "
                f"{clearance:g} m (uav radius {radius:g} m + margin {margin:g} m)")
