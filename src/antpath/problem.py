"""The query: a grid, a start, a goal, a cost model and a corner rule.

A :class:`Problem` validates the query when it is built and precomputes what every planner
needs: a padded flat occupancy array (a one-cell blocked border makes bounds checks free in
the kernels), the 26 move offsets, the cells each move must find free under the chosen
corner rule, and the cost of each move.
"""

from __future__ import annotations

import itertools

import numpy as np

from . import _kernels
from ._kernels import MOVES  # the 26 unit moves (dx, dy, dz), one order for every planner
from .cost import CostModel
from .errors import InvalidParameterError, InvalidProblemError
from .grid import VoxelGrid, _as_index

__all__ = ["Problem", "CORNER_RULES", "MOVES"]

CORNER_RULES = ("strict", "loose")


def _box_cells(d) -> list[tuple[int, int, int]]:
    """Cells other than the source in the box spanned by a move ``d`` (target included)."""
    axes = [(0, v) if v else (0,) for v in d]
    return [c for c in itertools.product(*axes) if c != (0, 0, 0)]


class Problem:
    """A path-planning query on a voxel grid.

    Parameters
    ----------
    grid : VoxelGrid
        The map; it is not modified.
    start, goal : sequence of 3 ints
        0-based cell indices ``(x, y, z)``.
    cost : CostModel, optional
        Path cost W = L + k·h (paper eq. 10); default ``CostModel()`` (k = 1, ascent).
    corner : {"strict", "loose"}, default "strict"
        ``"strict"``: a move is legal only when every cell of the box spanned by source and
        target is free (2, 4 or 8 cells) -- no cutting of corners or edges, as a real UAV
        needs and as the Moving AI 3D benchmark assumes.  ``"loose"``: any free neighbour is
        reachable (the paper as written).

    Raises
    ------
    InvalidProblemError
        If start or goal lies outside the grid or in an occupied cell.
    """

    def __init__(self, grid: VoxelGrid, start, goal, *, cost: CostModel | None = None,
                 corner: str = "strict"):
        if not isinstance(grid, VoxelGrid):
            raise InvalidParameterError("grid must be a VoxelGrid")
        if corner not in CORNER_RULES:
            raise InvalidParameterError(
                f"corner rule must be one of {', '.join(CORNER_RULES)}, got {corner!r}")
        self.grid = grid
        if cost is not None and not isinstance(cost, CostModel):
            raise InvalidParameterError(f"cost must be a CostModel, got {type(cost).__name__}")
        self.cost = cost if cost is not None else CostModel()
        self.corner = corner
        self.start = self._check_endpoint("start", start)
        self.goal = self._check_endpoint("goal", goal)
        self._build_tables()

    def _check_endpoint(self, what: str, cell) -> tuple[int, int, int]:
        c = _as_index(cell)
        if c is None or len(c) != 3:
            raise InvalidProblemError(f"{what} must be three integers x,y,z, got {cell!r}")
        dims = "x".join(map(str, self.grid.shape))
        if not self.grid.contains(c):
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} is outside the {dims} grid "
                f"(valid x 0..{self.grid.shape[0] - 1}, y 0..{self.grid.shape[1] - 1}, "
                f"z 0..{self.grid.shape[2] - 1})")
        if self.grid.occupancy[c]:
            raise InvalidProblemError(
                f"{what} {c[0]},{c[1]},{c[2]} (cell number {self.grid.cell_to_number(c)}) "
                f"is inside an obstacle")
        return c  # type: ignore[return-value]

    # ----------------------------------------------------------- kernel tables
    def _build_tables(self) -> None:
        nx, ny, nz = self.grid.shape
        self.padded_shape = (nx + 2, ny + 2, nz + 2)
        px, py, _ = self.padded_shape
        self.strides = np.array([1, px, px * py], dtype=np.int64)
        # Blocked border: anything outside the grid counts as occupied.
        self.blocked = self.grid.padded_blocked()
        self.move_offsets = MOVES @ self.strides
        checks = np.zeros((26, 7), dtype=np.int64)
        counts = np.zeros(26, dtype=np.int64)
        for i, d in enumerate(MOVES):
            cells = _box_cells(tuple(d)) if self.corner == "strict" else [tuple(d)]
            counts[i] = len(cells)
            checks[i, :len(cells)] = np.asarray(cells, dtype=np.int64) @ self.strides
        self.check_offsets = checks
        self.check_counts = counts
        cs = self.grid.cell_size
        self.move_lengths = np.sqrt((MOVES * MOVES).sum(axis=1).astype(float)) * cs
        self.move_climbs = self.cost.step_climb(MOVES[:, 2]) * cs
        self.move_costs = self.cost.edge_costs(MOVES, cs)
        self.start_flat = self.to_flat(self.start)
        self.goal_flat = self.to_flat(self.goal)
        # planners share a Problem: none may change its tables
        for table in (self.strides, self.move_offsets, self.check_offsets,
                      self.check_counts, self.move_lengths, self.move_climbs, self.move_costs):
            table.setflags(write=False)
        self._tables = _kernels.Tables(self.blocked, px, px * py, self.start_flat, self.goal_flat,
                              self.move_offsets, self.check_offsets, self.check_counts,
                              self.move_costs)

    @property
    def tables(self) -> _kernels.Tables:
        """The flat tables every kernel of :mod:`antpath._kernels` takes, as one named tuple:
        ``blocked``, the flat strides ``px`` (of y) and ``pxy`` (of z), ``start`` and ``goal``
        as flat cells, ``move_offsets``, ``check_offsets``, ``check_counts`` and
        ``move_costs``."""
        return self._tables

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

    def is_legal_move(self, a, b) -> bool:
        """Whether the single move from cell ``a`` to cell ``b`` is legal (plain Python)."""
        if not (self.grid.is_free(a) and self.grid.is_free(b)):
            return False
        a = np.asarray(a, dtype=np.int64)
        d = np.asarray(b, dtype=np.int64) - a
        if np.abs(d).max() != 1:
            return False
        boxes = _box_cells(tuple(d)) if self.corner == "strict" else [tuple(d)]
        return all(self.grid.is_free(a + np.asarray(c)) for c in boxes)

    def to_dict(self) -> dict:
        """The query as plain data (recorded in every result)."""
        return {"map": self.grid.name, "shape": list(self.grid.shape),
                "cell_size": self.grid.cell_size, "origin": self.grid.origin.tolist(),
                "start": list(self.start),
                "goal": list(self.goal), "corner": self.corner, **self.cost.to_dict()}

    def __repr__(self) -> str:
        return (f"Problem({self.grid!r}, start={self.start}, goal={self.goal}, "
                f"corner={self.corner!r}, {self.cost})")
