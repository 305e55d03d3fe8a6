"""The voxel world: a read-only 3D occupancy grid with metric placement.

Cells are indexed ``[x, y, z]`` (0-based).  Besides indices the paper numbers its cells
1..N (paper formulas 1-2): the number ``g`` grows fastest along x, then y, then z, and a
cell's centre lies at ``index + 0.5`` in cell units.  The paper's prose example puts the
first centre at (1.5, 1.5, 1.5), but its own formula 1 gives (0.5, 0.5, 0.5); we follow
the formula.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .errors import InvalidParameterError, InvalidProblemError

__all__ = ["VoxelGrid", "MAX_CELLS", "check_grid_shape", "check_placement"]

#: Largest grid accepted (about 1.07e9 cells: 1 GiB of occupancy before any planning).
MAX_CELLS = 2**30


def check_grid_shape(shape, *, path: str | None = None, line: int | None = None):
    """Raise a one-line :class:`MapFormatError` when a grid of ``shape`` is too large."""
    from .errors import MapFormatError

    n = 1
    for s in shape:
        n *= int(s)
    if n > MAX_CELLS:
        raise MapFormatError(
            f"grid {'x'.join(str(int(s)) for s in shape)} has {n:,} cells, more than the "
            f"{MAX_CELLS:,} antpath can hold", path=path, line=line)


def check_placement(shape, cell_size: float, origin) -> None:
    """Raise :class:`InvalidParameterError` unless every position and every path cost on a
    grid of ``shape``, ``cell_size`` and ``origin`` is a finite float.

    The far corner ``origin + shape * cell_size`` bounds every cell centre; a path visits
    each cell at most once, so ``n_cells * cell_size * 4`` bounds its length plus its climb
    (``antpath plan`` checks its climb weight against that bound).
    """
    size = np.asarray([float(s) for s in shape], dtype=float)
    org = np.asarray(origin, dtype=float).reshape(-1)
    with np.errstate(over="ignore", invalid="ignore"):
        far = np.abs(org) + size * float(cell_size)
        bound = float(np.prod(size)) * float(cell_size) * 4.0
    if not (np.all(np.isfinite(far)) and math.isfinite(bound)):
        dims = "x".join(str(int(s)) for s in shape)
        raise InvalidParameterError(
            f"a {dims} grid of {float(cell_size):g} m cells at origin "
            f"({', '.join(f'{v:g}' for v in org)}) has positions or path costs beyond the "
            f"floating-point range; use a smaller cell size or origin")


def _number_text(value) -> str:
    """A cell number as a message shows it (an integer of thousands of digits cannot be
    printed whole)."""
    if isinstance(value, int) and abs(value) >= 10**30:
        return "(an integer of more than 30 digits)"
    return str(value) if isinstance(value, int | np.integer) else repr(value)[:40]


def _check_positive(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(value, bool) or not math.isfinite(v) or v <= 0:
        raise InvalidParameterError(f"{name} must be a positive finite number, got {value!r}")
    return v


def cell_number(cell, shape) -> int:
    """Paper cell number g of a cell inside a grid of ``shape`` (1-based, x fastest, then y,
    then z; paper eq. 2)."""
    x, y, z = cell
    nx, ny, _ = shape
    return int(x) + nx * (int(y) + ny * int(z)) + 1


def as_index(cell) -> tuple[int, ...] | None:
    """``cell`` as a tuple of ints, or None if it is not a sequence of whole numbers."""
    if isinstance(cell, str | bytes):
        return None
    try:
        vals = list(cell)
    except TypeError:
        return None
    out = []
    for v in vals:
        if isinstance(v, bool | np.bool_):
            return None
        try:
            f = float(v)
        except (TypeError, ValueError, OverflowError):
            return None
        if not math.isfinite(f) or f != int(f):
            return None
        out.append(int(f))
    return tuple(out)


class VoxelGrid:
    """A 3D occupancy grid of cubic cells.

    Parameters
    ----------
    occupancy : array_like of bool, shape (nx, ny, nz)
        ``True`` where a cell is occupied.  The array is copied and frozen.
    cell_size : float, default 1.0
        Edge length of one cubic cell in metres.
    origin : sequence of 3 floats, default (0, 0, 0)
        World position in metres of the grid's outer corner (the low corner of cell 0,0,0).
    name : str, optional
        Human-readable name (a scene name or file stem).

    Examples
    --------
    >>> g = VoxelGrid(np.zeros((10, 10, 5), bool))
    >>> g.cell_to_number((0, 0, 0)), g.cell_to_number((9, 9, 4))
    (1, 500)
    >>> g.number_to_center(1).tolist(), g.number_to_center(500).tolist()
    ([0.5, 0.5, 0.5], [9.5, 9.5, 4.5])
    """

    def __init__(self, occupancy, *, cell_size: float = 1.0, origin=(0.0, 0.0, 0.0),
                 name: str = ""):
        # Fortran order: x varies fastest in memory, as in the paper numbering and the kernels
        occ = np.array(occupancy, dtype=bool, copy=True, order="F")
        if occ.ndim != 3 or min(occ.shape) < 1:
            raise InvalidParameterError(
                f"occupancy must be a non-empty 3D array, got shape {occ.shape}")
        occ.setflags(write=False)
        self._occ = occ
        self._n_occupied = None
        self._padded: np.ndarray | None = None
        self.cell_size = _check_positive("cell_size", cell_size)
        org = np.asarray(origin, dtype=float).reshape(-1)
        if org.shape != (3,) or not np.all(np.isfinite(org)):
            raise InvalidParameterError(f"origin must be 3 finite numbers, got {origin!r}")
        check_placement(occ.shape, self.cell_size, org)
        org.setflags(write=False)
        self.origin = org
        self.name = name

    # ------------------------------------------------------------------ basics
    @property
    def occupancy(self) -> np.ndarray:
        """Read-only boolean array ``[x, y, z]``; ``True`` means occupied."""
        return self._occ

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(s) for s in self._occ.shape)  # type: ignore[return-value]

    @property
    def n_cells(self) -> int:
        return int(self._occ.size)

    @property
    def n_occupied(self) -> int:
        # counted once: the occupancy is frozen, and a colony run's set-up asks for it
        # (benchmarks/aco.py's set-up column)
        if self._n_occupied is None:
            self._n_occupied = int(np.count_nonzero(self._occ))
        return self._n_occupied

    def __repr__(self) -> str:
        nx, ny, nz = self.shape
        label = f"{self.name!r}, " if self.name else ""
        return (f"VoxelGrid({label}{nx}x{ny}x{nz}, {self.n_occupied} occupied, "
                f"cell_size={self.cell_size:g} m)")

    def __eq__(self, other) -> bool:
        if not isinstance(other, VoxelGrid):
            return NotImplemented
        return (self.shape == other.shape and self.cell_size == other.cell_size
                and np.array_equal(self.origin, other.origin)
                and np.array_equal(self._occ, other._occ))

    __hash__ = None  # type: ignore[assignment]

    def contains(self, cell) -> bool:
        """Whether the 0-based index ``cell`` lies inside the grid."""
        c = as_index(cell)
        return c is not None and len(c) == 3 and \
            all(0 <= v < s for v, s in zip(c, self.shape, strict=True))

    def is_free(self, cell) -> bool:
        """Whether ``cell`` lies inside the grid and is not occupied."""
        return self.contains(cell) and not bool(self._occ[as_index(cell)])

    # -------------------------------------------------- paper numbering (eq. 1-2)
    def cell_to_number(self, cell) -> int:
        """Paper cell number g (1-based, x fastest, then y, then z; paper eq. 2)."""
        x, y, z = (int(v) for v in cell)
        if not self.contains((x, y, z)):
            raise InvalidProblemError(f"cell {x},{y},{z} is outside the {self._dims()} grid")
        return cell_number((x, y, z), self.shape)

    def number_to_cell(self, number: int) -> tuple[int, int, int]:
        """0-based index of paper cell number g (inverse of :meth:`cell_to_number`)."""
        g = int(number)
        if g != number or not 1 <= g <= self.n_cells:
            raise InvalidProblemError(
                f"cell number {_number_text(number)} is out of range 1..{self.n_cells} for the "
                f"{self._dims()} grid")
        nx, ny, _ = self.shape
        k = g - 1
        return (k % nx, (k // nx) % ny, k // (nx * ny))

    def number_to_center(self, number: int) -> np.ndarray:
        """Cell centre in cell units (paper eq. 1): ``index + 0.5``, without origin/scale."""
        return np.asarray(self.number_to_cell(number), dtype=float) + 0.5

    def occupied_numbers(self) -> np.ndarray:
        """Sorted paper numbers of the occupied cells (the paper's matrix Ob)."""
        idx = np.flatnonzero(self._occ.ravel(order="F"))
        return (idx + 1).astype(np.int64)

    @classmethod
    def from_occupied_numbers(cls, shape, numbers: Iterable[int], **kwargs) -> VoxelGrid:
        """Build a grid of ``shape`` whose occupied cells are the paper numbers given."""
        shape = tuple(int(s) for s in shape)
        check_grid_shape(shape)
        flat = np.zeros(int(np.prod(shape)), dtype=bool)
        raw = list(numbers)
        for v in raw:
            if isinstance(v, bool | np.bool_) or as_index([v]) is None:
                raise InvalidProblemError(f"cell number {_number_text(v)} is not a whole "
                                          f"number")
            if not 1 <= v <= flat.size:
                raise InvalidProblemError(
                    f"cell number {_number_text(v)} is out of range 1..{flat.size} for the "
                    f"{'x'.join(map(str, shape))} grid")
        nums = np.asarray(raw, dtype=np.int64)
        if nums.size and (nums.min() < 1 or nums.max() > flat.size):
            bad = nums[(nums < 1) | (nums > flat.size)][0]
            raise InvalidProblemError(
                f"cell number {bad} is out of range 1..{flat.size} for the "
                f"{'x'.join(map(str, shape))} grid")
        flat[nums - 1] = True
        return cls(flat.reshape(shape, order="F"), **kwargs)

    # ------------------------------------------------------------ world metres
    def cell_to_world(self, cells) -> np.ndarray:
        """World position (metres) of cell centres; accepts one cell or an (n, 3) array."""
        c = np.asarray(cells, dtype=float)
        return self.origin + (c + 0.5) * self.cell_size

    def world_to_cell(self, points) -> np.ndarray:
        """Index of the cell containing each world point (metres); no bounds check."""
        p = np.asarray(points, dtype=float)
        return np.floor((p - self.origin) / self.cell_size).astype(np.int64)

    def padded_blocked(self) -> np.ndarray:
        """Occupancy with a one-cell blocked border, flat, x fastest, as ``uint8``, read-only.

        The kernels' view of the map, made once per grid (a grid never changes) and shared by
        every :class:`~antpath.space.Space` built on it -- also the one-query spaces of
        ``Problem(grid, ...)``, which on a 7.8 M-cell map would otherwise pad it again for
        every query.  A space that changes its map copies it first.
        """
        if self._padded is None:
            nx, ny, nz = self.shape
            pad = np.ones((nx + 2, ny + 2, nz + 2), dtype=np.uint8, order="F")
            pad[1:-1, 1:-1, 1:-1] = self._occ
            flat = pad.ravel(order="F")  # a view: x varies fastest
            flat.setflags(write=False)
            self._padded = flat
        return self._padded

    # --------------------------------------------------------------- helpers
    def with_occupancy(self, occupancy, *, name: str | None = None) -> VoxelGrid:
        """A new grid with the same placement and a different occupancy array."""
        return VoxelGrid(occupancy, cell_size=self.cell_size, origin=self.origin,
                         name=self.name if name is None else name)

    def _dims(self) -> str:
        return "x".join(str(s) for s in self.shape)
