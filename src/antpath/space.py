"""The space: one map made ready for queries.

A :class:`Space` holds what every query on one map shares -- the grid, the cost model, the
corner rule, the padded flat tables the kernels read, and the state planners derive from the
map (the colony's legal-move cache, the guided preset's coarse blocks, visibility tables,
search arrays).  It is built once per map; a query, ``Problem(space, start, goal)``
(:class:`antpath.problem.Problem`), is a space plus a start and a goal and costs next to
nothing to make, so a study of a thousand
scenarios on one map, the legs of a tour and the replans of a flight all share one space.

The space is also the map that changes: :meth:`Space.update` marks cells occupied or free in
place, returns the cells whose state really changed and bumps :attr:`Space.version`; the state
derived from the old map is dropped or repaired, never served stale.  This is the design of
OMPL, whose ``SpaceInformation`` (the space, its validity checker) is kept apart from the
``ProblemDefinition`` (start and goal), and of scikit-image's ``MCP``, built once from a cost
array and asked ``find_costs(starts, ends)`` per query.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable, Hashable

import numpy as np

from . import _kernels
from ._kernels import MOVES  # the 26 unit moves (dx, dy, dz), one order for every planner
from .cores import usable_cores
from .cost import CostModel
from .errors import InvalidParameterError, InvalidProblemError
from .grid import VoxelGrid, as_index, cell_number

__all__ = ["Space", "CORNER_RULES", "KEPT_ARRAYS", "KeptArrays", "MOVES", "SearchArrays"]

CORNER_RULES = ("strict", "loose")



def box_cells(d) -> list[tuple[int, int, int]]:
    """Cells other than the source in the box spanned by a move ``d`` (target included):
    the cells a move must find free under the strict corner rule."""
    axes = [(0, v) if v else (0,) for v in d]
    return [c for c in itertools.product(*axes) if c != (0, 0, 0)]


class SearchArrays(threading.local):
    """The exact search's arrays (``state``, ``g``, ``parent``), one set per thread, shared
    by every space of the process: a query made with ``Problem(grid, ...)`` builds a space of
    its own, and a study, a benchmark or a script asking many such queries on one big map
    must not pay for fresh arrays each time.

    The kernel leaves ``state`` all zero again, so the next query can start at once; reusing
    the arrays spares the page faults of fresh ones, which on a 7.8 M-cell map cost more than
    the search itself (Complex, 4 queries: 22-29 ms kept against 37-51 ms fresh,
    ``benchmarks/space.py``).  Maps under
    ``KeptArrays.MIN_CELLS`` get fresh arrays (cheap there); the kept set follows the last
    big map.
    """

    def __init__(self):
        self.arrays = None

    def get(self, n: int):
        if n < KeptArrays.MIN_CELLS:
            return fresh_search_arrays(n)
        if self.arrays is None or self.arrays[0].shape[0] != n:
            self.arrays = KEPT_ARRAYS.borrow(n)
        return self.arrays


class KeptArrays:
    """Map-sized search arrays ``(state, g, parent)`` kept for the process between
    searches, for threads that come and go (a tour's leg threads borrow a set per call and
    give it back; :class:`SearchArrays` keeps one per thread).  Only maps of at least
    ``MIN_CELLS`` cells are kept, only sets of the last such size, and at most one per
    usable core.  A set is given back only with ``state`` all zero (every search leaves it
    so, finished or abandoned)."""

    MIN_CELLS = 1 << 20

    def __init__(self):
        self.lock = threading.Lock()
        self.cells = 0
        self.free: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def borrow(self, n: int):
        with self.lock:
            if n == self.cells and self.free:
                return self.free.pop()
        return fresh_search_arrays(n)

    def give_back(self, arrays) -> None:
        n = arrays[0].shape[0]
        if n < self.MIN_CELLS:
            return
        with self.lock:
            if n != self.cells:
                self.cells, self.free = n, []
            if len(self.free) < usable_cores():
                self.free.append(arrays)


def fresh_search_arrays(n: int):
    """New ``(state, g, parent)`` arrays for an exact search over ``n`` flat cells."""
    return np.zeros(n, np.uint8), np.empty(n, np.float64), np.empty(n, np.int64)


KEPT_ARRAYS = KeptArrays()
_SEARCH = SearchArrays()


class Space:
    """A voxel map ready for path queries: grid, cost model, corner rule and shared tables.

    Parameters
    ----------
    grid : VoxelGrid
        The map.  It is not modified: :meth:`update` works on the space's own copy.
    cost : CostModel, optional
        Path cost W = L + k·h (paper eq. 10); default ``CostModel()`` (k = 1, ascent).
    corner : {"strict", "loose"}, default "strict"
        ``"strict"``: a move is legal only when every cell of the box spanned by source and
        target is free (2, 4 or 8 cells) -- no cutting of corners or edges, as a real UAV
        needs and as the Moving AI 3D benchmark assumes.  ``"loose"``: any free neighbour is
        reachable (the paper as written).

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import AStar, Problem, Space, VoxelGrid
    >>> space = Space(VoxelGrid(np.zeros((4, 4, 1), bool)))
    >>> [round(AStar().solve(Problem(space, (0, 0, 0), (x, y, 0))).cost, 3)
    ...  for x, y in [(3, 0), (3, 3)]]
    [3.0, 4.243]
    >>> space.update(occupied=[(1, 1, 0)]).tolist()
    [[1, 1, 0]]
    >>> round(AStar().solve(Problem(space, (0, 0, 0), (3, 3, 0))).cost, 3)
    5.414
    """

    def __init__(self, grid: VoxelGrid, *, cost: CostModel | None = None,
                 corner: str = "strict"):
        if not isinstance(grid, VoxelGrid):
            raise InvalidParameterError("grid must be a VoxelGrid")
        if corner not in CORNER_RULES:
            raise InvalidParameterError(
                f"corner rule must be one of {', '.join(CORNER_RULES)}, got {corner!r}")
        if cost is not None and not isinstance(cost, CostModel):
            raise InvalidParameterError(f"cost must be a CostModel, got {type(cost).__name__}")
        self._grid: VoxelGrid | None = grid
        self._placement = (grid.cell_size, grid.origin, grid.name)
        self.cost = cost if cost is not None else CostModel()
        self.corner = corner
        #: bumped by every :meth:`update` that changed a cell
        self.version = 0
        self._derived: dict = {}
        self._build_tables()

    # ----------------------------------------------------------- kernel tables
    def _build_tables(self) -> None:
        nx, ny, nz = self._grid.shape
        self.shape = (nx, ny, nz)
        self.padded_shape = (nx + 2, ny + 2, nz + 2)
        px, py, _ = self.padded_shape
        self.strides = np.array([1, px, px * py], dtype=np.int64)
        # Blocked border: anything outside the grid counts as occupied.  The grid's own
        # read-only array until the first update, then the space's copy.
        self.blocked = self._grid.padded_blocked()
        self.move_offsets = MOVES @ self.strides
        checks = np.zeros((26, 7), dtype=np.int64)
        counts = np.zeros(26, dtype=np.int64)
        for i, d in enumerate(MOVES):
            cells = box_cells(tuple(d)) if self.corner == "strict" else [tuple(d)]
            counts[i] = len(cells)
            checks[i, :len(cells)] = np.asarray(cells, dtype=np.int64) @ self.strides
        self.check_offsets = checks
        self.check_counts = counts
        cs = self._grid.cell_size
        self.move_lengths = np.sqrt((MOVES * MOVES).sum(axis=1).astype(float)) * cs
        self.move_climbs = self.cost.step_climb(MOVES[:, 2]) * cs
        self.move_costs = self.cost.edge_costs(MOVES, cs)
        # queries share a space: none may change its tables
        for table in (self.strides, self.move_offsets, self.check_offsets,
                      self.check_counts, self.move_lengths, self.move_climbs, self.move_costs):
            table.setflags(write=False)

    @property
    def cell_size(self) -> float:
        """Edge length of a cell in metres (the grid's, read without making a grid)."""
        return self._placement[0]

    @property
    def grid(self) -> VoxelGrid:
        """The map as it is now: the grid the space was built on until an :meth:`update`
        changes a cell, then a new grid of the changed map, made when first asked for (3.2-3.6
        ms on Moving AI Complex's 7.8 M cells, ``benchmarks/space.py``: hot paths read
        :attr:`shape`, :attr:`cell_size` and ``blocked`` instead)."""
        if self._grid is None:
            interior = self.blocked.reshape(self.padded_shape, order="F")[1:-1, 1:-1, 1:-1]
            cell_size, origin, name = self._placement
            self._grid = VoxelGrid(interior.astype(bool), cell_size=cell_size, origin=origin,
                                   name=name)
        return self._grid

    def tables(self, start_flat: int, goal_flat: int) -> _kernels.Tables:
        """The kernels' tables for one query between two flat cells: ``blocked``, the flat
        strides ``px`` (of y) and ``pxy`` (of z), ``start``, ``goal``, ``move_offsets``,
        ``check_offsets``, ``check_counts`` and ``move_costs``."""
        px, py, _ = self.padded_shape
        return _kernels.Tables(self.blocked, px, px * py, int(start_flat), int(goal_flat),
                               self.move_offsets, self.check_offsets, self.check_counts,
                               self.move_costs)

    @property
    def bound_terms(self) -> tuple[float, float, bool]:
        """``(cell_size, climb_weight, climb_abs)``: the cost model as the kernels' lower
        bound and search take it."""
        return (float(self.cell_size), float(self.cost.climb_weight),
                self.cost.climb == "abs")

    # ----------------------------------------------------------------- cells
    def to_flat(self, cells):
        """Flat index in the padded kernel layout of one 0-based cell (an int) or of an
        ``(n, 3)`` array of cells (an array)."""
        flat = (np.asarray(cells, dtype=np.int64) + 1) @ self.strides
        return int(flat) if flat.ndim == 0 else flat

    def from_flat(self, flat) -> np.ndarray:
        """0-based cell indices ``(n, 3)`` of flat padded indices."""
        f = np.asarray(flat, dtype=np.int64)
        px, py, _ = self.padded_shape
        return np.stack([f % px, (f // px) % py, f // (px * py)], axis=-1) - 1

    def check_cell(self, what: str, cell) -> tuple[int, int, int]:
        """``cell`` as a tuple when it lies inside the grid in a free cell; otherwise an
        :class:`InvalidProblemError` naming ``what`` (``"start"``, ``"waypoint 3"``...)."""
        c = as_index(cell)
        if c is None or len(c) != 3:
            raise InvalidProblemError(f"{what} must be three integers x,y,z, got {cell!r}")
        shape = self.shape
        if not all(0 <= v < n for v, n in zip(c, shape, strict=True)):
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} is outside the {'x'.join(map(str, shape))} "
                f"grid (valid x 0..{shape[0] - 1}, y 0..{shape[1] - 1}, "
                f"z 0..{shape[2] - 1})")
        if self.blocked[self.to_flat(c)]:
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} (cell number {cell_number(c, shape)}) is "
                f"inside an obstacle")
        return c  # type: ignore[return-value]

    def is_legal_move(self, a, b) -> bool:
        """Whether the single move from cell ``a`` to cell ``b`` is legal (plain Python)."""
        a = np.asarray(a, dtype=np.int64)
        d = np.asarray(b, dtype=np.int64) - a
        if d.shape != (3,) or np.abs(d).max() != 1 or not (self.is_free(a) and self.is_free(b)):
            return False
        boxes = box_cells(tuple(d)) if self.corner == "strict" else [tuple(d)]
        return all(self.is_free(a + np.asarray(c)) for c in boxes)

    def is_free(self, cell) -> bool:
        """Whether ``cell`` lies inside the grid and is free, on the map as it is now."""
        c = as_index(cell)
        return c is not None and len(c) == 3 and \
            all(0 <= v < n for v, n in zip(c, self.shape, strict=True)) and \
            not self.blocked[self.to_flat(c)]

    # ---------------------------------------------------------------- search
    def search_arrays(self):
        """The exact search's ``(state, g, parent)`` arrays for this thread, of this space's
        size (kept across spaces on big maps: see :class:`SearchArrays`)."""
        return _SEARCH.get(self.blocked.shape[0])

    # --------------------------------------------------------- derived state
    def derived(self, key: Hashable, build: Callable[[], object]):
        """The state derived from this map under ``key``, built by ``build()`` the first
        time it is asked for and kept until an :meth:`update` changes the map.

        Planners keep here what every query on the map can share: the colony's legal-move
        cache, the guided preset's coarse blocks, visibility tables.
        """
        try:
            return self._derived[key]
        except KeyError:
            value = self._derived[key] = build()
            return value

    @property
    def move_mask(self) -> np.ndarray:
        """The colony's cache of each cell's legal moves (:func:`antpath._kernels
        .candidate_weights`): zeros until ants arrive, so its pages cost memory only where
        ants walk; :meth:`update` clears the entries a change can reach."""
        return self.derived("move_mask", lambda: np.zeros(self.blocked.shape[0], np.uint32))

    # ----------------------------------------------------------------- change
    def update(self, *, occupied=(), free=()) -> np.ndarray:
        """Mark ``occupied`` cells occupied and ``free`` cells free (each an ``(n, 3)``
        array-like of 0-based cells); return the cells whose state changed, ``(m, 3)``.

        The grid, the kernels' ``blocked`` table (in place: queries made before see the new
        map) and :attr:`version` change; derived state is repaired where the change can
        reach it (the legal-move cache) or dropped (the rest).  A cell named in both lists
        ends free.  Raises :class:`InvalidProblemError` for cells outside the grid.
        """
        occ_cells = self._cells_inside(occupied, "occupied")
        free_cells = self._cells_inside(free, "free")
        flat = self.to_flat(np.concatenate([occ_cells, free_cells])).reshape(-1)
        state = np.r_[np.ones(len(occ_cells), np.uint8), np.zeros(len(free_cells), np.uint8)]
        # one state per cell, the last named winning (so a cell in both lists ends free)
        cells, last = np.unique(flat[::-1], return_index=True)
        state = state[::-1][last]
        moved = self.blocked[cells] != state
        cells, state = cells[moved], state[moved]
        if len(cells) == 0:
            return np.zeros((0, 3), np.int64)
        if not self.blocked.flags.writeable:  # still the grid's shared array: copy on write
            self.blocked = self.blocked.copy()
        self.blocked[cells] = state
        self._grid = None  # made again from ``blocked`` when asked for
        mask = self._derived.get("move_mask")
        self._derived = {}
        if mask is not None:  # a cell's legal moves depend on its 26 neighbours only
            mask[(cells[:, None] + np.append(self.move_offsets, 0)[None, :]).ravel()] = 0
            self._derived["move_mask"] = mask
        self.version += 1
        changed = self.from_flat(cells).reshape(-1, 3)
        return changed[np.lexsort(changed.T[::-1])]

    def _cells_inside(self, cells, what: str) -> np.ndarray:
        arr = np.asarray(cells, dtype=np.int64).reshape(-1, 3) if len(cells) else \
            np.zeros((0, 3), np.int64)
        shape = np.asarray(self.shape)
        bad = ((arr < 0) | (arr >= shape)).any(axis=1)
        if bad.any():
            c = arr[np.argmax(bad)]
            raise InvalidProblemError(
                f"{what} cell {c[0]},{c[1]},{c[2]} is outside the "
                f"{'x'.join(map(str, self.shape))} grid")
        return arr

    def to_dict(self) -> dict:
        """The space as plain data (recorded in every result with its query)."""
        cell_size, origin, name = self._placement
        return {"map": name, "shape": list(self.shape), "cell_size": cell_size,
                "origin": origin.tolist(), "corner": self.corner, **self.cost.to_dict()}

    def __repr__(self) -> str:
        return f"Space({self.grid!r}, corner={self.corner!r}, {self.cost})"
