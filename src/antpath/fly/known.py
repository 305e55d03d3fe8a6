"""What the UAV knows of the map: the one adapter between the flight and the per-map space.

Each cell is unknown, known free or known occupied; the planners see a padded flat
``blocked`` array (the layout of :class:`antpath.problem.Problem`) in which a cell is blocked
when it is known occupied, or unknown and ``unknown="occupied"``.  :meth:`KnownMap.observe`
writes what the sensor saw into that array *in place* and returns the cells whose blocked
state changed, which is what an incremental planner needs to hear about.

This is the only place that builds kernel tables for the known map; when the per-map
``Space`` of issue 17 lands, ``_space``/``tables``/``observe`` become calls on it.
"""

from __future__ import annotations

import numpy as np

from ..cost import CostModel
from ..errors import InvalidParameterError
from ..grid import VoxelGrid
from ..problem import Problem

__all__ = ["KnownMap", "UNKNOWN_RULES", "UNKNOWN", "FREE", "OCCUPIED"]

UNKNOWN, FREE, OCCUPIED = 0, 1, 2
UNKNOWN_RULES = ("free", "occupied")


class KnownMap:
    """The UAV's map: a state per cell (``UNKNOWN``, ``FREE``, ``OCCUPIED``) and the flat
    ``blocked`` array the planners read.

    Parameters
    ----------
    like : VoxelGrid
        The true map, for its shape, cell size and origin only (its cells stay unknown).
    start, goal : 3 ints
        The query; both are known free from the start (the start is where the UAV is, the
        goal is free in the true map, which :func:`antpath.fly.fly` checks).
    prior : bool array shaped like ``like``, optional
        A prior map: every cell known, occupied where ``True``.  Default: all unknown.
    unknown : {"free", "occupied"}
        How an unknown cell counts for the planners.
    cost, corner
        As for :class:`~antpath.problem.Problem`.
    """

    def __init__(self, like: VoxelGrid, start, goal, *, prior=None, unknown: str = "free",
                 cost: CostModel | None = None, corner: str = "strict"):
        if unknown not in UNKNOWN_RULES:
            raise InvalidParameterError(
                f"unknown must be one of {', '.join(UNKNOWN_RULES)}, got {unknown!r}")
        self.unknown = unknown
        self.grid = like
        if prior is None:
            self.state = np.zeros(like.shape, np.uint8, order="F")
        else:
            self.state = np.where(np.asarray(prior, bool), OCCUPIED, FREE).astype(
                np.uint8, order="F")
        for cell in (start, goal):
            self.state[tuple(cell)] = FREE
        self._space = Problem(like.with_occupancy(self.occupancy()), start, goal, cost=cost,
                              corner=corner)
        self.blocked = self._space.blocked.copy()   # ours, written in place
        self._tables = self._space.tables._replace(blocked=self.blocked)
        self.start, self.goal = self._space.start, self._space.goal
        self.cost, self.corner = self._space.cost, corner

    # -------------------------------------------------------------- the planners' view
    def occupancy(self) -> np.ndarray:
        """The blocked cells as the planners count them (bool, shaped like the grid)."""
        occ = self.state == OCCUPIED
        if self.unknown == "occupied":
            occ |= self.state == UNKNOWN
        return occ

    def tables(self, start) -> object:
        """The kernel tables of the known map for a query from ``start`` (a cell) to the
        goal; they share :attr:`blocked`, so they follow every :meth:`observe`."""
        return self._tables._replace(start=self.to_flat(start))

    def problem(self, start, *, optimistic: bool = False) -> Problem:
        """A :class:`Problem` on a snapshot of the known map (for A* from scratch and
        checks); ``optimistic`` counts unknown cells as free whatever :attr:`unknown`."""
        occ = self.state == OCCUPIED if optimistic else self.occupancy()
        return Problem(self.grid.with_occupancy(occ), start, self.goal, cost=self.cost,
                       corner=self.corner)

    def to_flat(self, cells):
        return self._space.to_flat(cells)

    def from_flat(self, flat) -> np.ndarray:
        return self._space.from_flat(flat)

    @property
    def move_offsets(self) -> np.ndarray:
        return self._space.move_offsets

    # ------------------------------------------------------------------- changes
    def observe(self, cells: np.ndarray, occupied: np.ndarray) -> np.ndarray:
        """Record that ``cells`` ``(n, 3)`` were seen, occupied where ``occupied``; update
        :attr:`blocked` in place; return the ``(m, 3)`` cells whose blocked state changed."""
        cells = np.asarray(cells, np.int64).reshape(-1, 3)
        idx = (cells[:, 0], cells[:, 1], cells[:, 2])
        new = np.where(np.asarray(occupied, bool), OCCUPIED, FREE).astype(np.uint8)
        self.state[idx] = new
        flat = self.to_flat(cells)
        now = (new == OCCUPIED).astype(np.uint8)
        moved = self.blocked[flat] != now
        self.blocked[flat[moved]] = now[moved]
        return cells[moved]

    def set_cells(self, cells: np.ndarray, occupied: bool) -> np.ndarray:
        """Mark ``cells`` known occupied or free (a scripted change the UAV is told of);
        returns the cells whose blocked state changed."""
        cells = np.asarray(cells, np.int64).reshape(-1, 3)
        return self.observe(cells, np.full(len(cells), bool(occupied)))
