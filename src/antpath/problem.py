"""The query: a space (map, cost model, corner rule) plus a start and a goal.

A :class:`Problem` validates its start and goal when it is built and hands every planner the
space's shared tables with its own two cells (:attr:`Problem.tables`).  Build a
:class:`~antpath.space.Space` once per map and make each query on it with
``Problem(space, start, goal)``; ``Problem(grid, start, goal, cost=..., corner=...)`` stays a
convenience that makes a space for one query.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable

import numpy as np

from . import _kernels
from .cost import CostModel
from .errors import InvalidParameterError
from .grid import VoxelGrid
from .space import CORNER_RULES, MOVES, Space

__all__ = ["Problem", "CORNER_RULES", "MOVES"]


class Problem:
    """A path-planning query on a voxel grid.

    Parameters
    ----------
    space : Space or VoxelGrid
        The map made ready for queries; a bare grid makes a space of its own with ``cost``
        and ``corner``.
    start, goal : sequence of 3 ints
        0-based cell indices ``(x, y, z)``.
    cost : CostModel, optional
        Path cost W = L + k·h (paper eq. 10); default ``CostModel()`` (k = 1, ascent).  Only
        with a grid: a space carries its own.
    corner : {"strict", "loose"}, optional
        The corner rule (see :class:`~antpath.space.Space`), default ``"strict"``.  Only with
        a grid.

    Raises
    ------
    InvalidProblemError
        If start or goal lies outside the grid or in an occupied cell.
    """

    def __init__(self, space: Space | VoxelGrid, start, goal, *,
                 cost: CostModel | None = None, corner: str | None = None):
        if isinstance(space, Space):
            if cost is not None or corner is not None:
                raise InvalidParameterError(
                    "a query on a Space takes the space's cost model and corner rule; "
                    "give cost and corner to Space(...)")
        elif isinstance(space, VoxelGrid):
            space = Space(space, cost=cost, corner="strict" if corner is None else corner)
        else:
            raise InvalidParameterError("grid must be a VoxelGrid")
        self.space = space
        self.start = space.check_cell("start", start)
        self.goal = space.check_cell("goal", goal)
        self.start_flat = space.to_flat(self.start)
        self.goal_flat = space.to_flat(self.goal)
        self._tables = space.tables(self.start_flat, self.goal_flat)
        self._derived: dict = {}
        self._version = space.version

    # what the space holds, read through the query
    grid = property(lambda self: self.space.grid, doc="The map (the space's grid).")
    cost = property(lambda self: self.space.cost, doc="The cost model W = L + k·h.")
    corner = property(lambda self: self.space.corner, doc="The corner rule.")
    padded_shape = property(lambda self: self.space.padded_shape)
    strides = property(lambda self: self.space.strides)
    blocked = property(lambda self: self.space.blocked)
    move_offsets = property(lambda self: self.space.move_offsets)
    check_offsets = property(lambda self: self.space.check_offsets)
    check_counts = property(lambda self: self.space.check_counts)
    move_lengths = property(lambda self: self.space.move_lengths)
    move_climbs = property(lambda self: self.space.move_climbs)
    move_costs = property(lambda self: self.space.move_costs)

    @property
    def tables(self) -> _kernels.Tables:
        """The flat tables every kernel of :mod:`antpath._kernels` takes, as one named tuple:
        ``blocked``, the flat strides ``px`` (of y) and ``pxy`` (of z), ``start`` and ``goal``
        as flat cells, ``move_offsets``, ``check_offsets``, ``check_counts`` and
        ``move_costs``."""
        if self.space.blocked is not self._tables.blocked:  # the space changed its map
            self._tables = self.space.tables(self.start_flat, self.goal_flat)
        return self._tables

    def derived(self, key: Hashable, build: Callable[[], object]):
        """State derived from this query (its map, start and goal) under ``key``, built once
        and kept until the space's map changes -- such as the guided preset's cost-to-go
        field, which the runs of one query share."""
        if self._version != self.space.version:
            self._derived, self._version = {}, self.space.version
        try:
            return self._derived[key]
        except KeyError:
            value = self._derived[key] = build()
            return value

    def to_flat(self, cells):
        """Flat index in the padded kernel layout of one 0-based cell (an int) or of an
        ``(n, 3)`` array of cells (an array)."""
        return self.space.to_flat(cells)

    def from_flat(self, flat) -> np.ndarray:
        """0-based cell indices ``(n, 3)`` of flat padded indices."""
        return self.space.from_flat(flat)

    def is_legal_move(self, a, b) -> bool:
        """Whether the single move from cell ``a`` to cell ``b`` is legal (plain Python)."""
        return self.space.is_legal_move(a, b)

    def to_dict(self) -> dict:
        """The query as plain data (recorded in every result)."""
        d = self.space.to_dict()
        return {"map": d["map"], "shape": d["shape"], "cell_size": d["cell_size"],
                "origin": d["origin"], "start": list(self.start), "goal": list(self.goal),
                "corner": d["corner"], **self.cost.to_dict()}

    def __repr__(self) -> str:
        return (f"Problem({self.grid!r}, start={self.start}, goal={self.goal}, "
                f"corner={self.corner!r}, {self.cost})")
