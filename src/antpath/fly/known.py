"""What the UAV knows of the map: the one adapter between the flight and the per-map space.

Each cell is unknown, known free or known occupied.  The planners see a
:class:`~antpath.space.Space` whose occupied cells are the known occupied ones, plus the
unknown ones when ``unknown="occupied"``; it is built once and changed in place by
:meth:`~antpath.space.Space.update`, so every query (``Problem(known.space, start, goal)``)
and every kernel table of the flight follows the map as it is learnt.
:meth:`KnownMap.observe` returns the cells whose state in that space changed, which is what
an incremental planner needs to hear about.  :func:`load_prior` reads a prior map from a
file and checks that it is a map of the same cells as the true one.
"""

from __future__ import annotations

import numpy as np

from ..cost import CostModel
from ..errors import InvalidParameterError
from ..grid import VoxelGrid
from ..problem import Problem
from ..space import Space

__all__ = ["KnownMap", "UNKNOWN_RULES", "UNKNOWN", "FREE", "OCCUPIED", "check_prior",
           "load_prior"]

UNKNOWN, FREE, OCCUPIED = 0, 1, 2
UNKNOWN_RULES = ("free", "occupied")


def check_prior(prior: VoxelGrid, like: VoxelGrid, *, label: str = "the prior map",
                what: str = "the true map") -> None:
    """Refuse a prior map ``prior`` whose shape or cell size differs from the true map
    ``like``'s; the one-line error says ``label`` is ..., but ``what`` is ...."""
    if prior.shape != like.shape or prior.cell_size != like.cell_size:
        raise InvalidParameterError(
            f"{label} is {'x'.join(map(str, prior.shape))} cells of {prior.cell_size:g} m, "
            f"but {what} is {'x'.join(map(str, like.shape))} cells of {like.cell_size:g} m")


def load_prior(source, like: VoxelGrid, *, label: str | None = None,
               what: str = "the true map", resolution: float | None = None,
               unknown: str = "free") -> VoxelGrid:
    """The prior map in the file ``source`` (any map format, or a built-in scene name, read
    as :func:`antpath.io.load_scene` reads it with ``resolution`` and ``unknown``), checked
    by :func:`check_prior` against the true map ``like`` (``label`` defaults to
    ``source``).  ``antpath fly --known`` and a study's ``prior`` both read it here.

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import VoxelGrid
    >>> load_prior("lab", VoxelGrid(np.zeros((3, 3, 1), bool)))
    Traceback (most recent call last):
    ...
    antpath.errors.InvalidParameterError: lab is 10x10x5 cells of 1 m, but the true map is ...
    """
    from ..io.maps import load_scene

    prior = load_scene(source, resolution=resolution, unknown=unknown).grid
    check_prior(prior, like, label=str(source) if label is None else label, what=what)
    return prior


class KnownMap:
    """The UAV's map: a state per cell (``UNKNOWN``, ``FREE``, ``OCCUPIED``) and the
    :attr:`space` the planners query.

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
        As for :class:`~antpath.space.Space`.

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import VoxelGrid
    >>> known = KnownMap(VoxelGrid(np.zeros((3, 3, 1), bool)), (0, 0, 0), (2, 2, 0))
    >>> known.observe([(1, 1, 0), (2, 1, 0)], [True, False]).tolist()   # one cell changed
    [[1, 1, 0]]
    >>> int(known.space.grid.occupancy.sum()), known.space.version
    (1, 1)
    """

    def __init__(self, like: VoxelGrid, start, goal, *, prior=None, unknown: str = "free",
                 cost: CostModel | None = None, corner: str = "strict"):
        if unknown not in UNKNOWN_RULES:
            raise InvalidParameterError(
                f"unknown must be one of {', '.join(UNKNOWN_RULES)}, got {unknown!r}")
        self.unknown = unknown
        if prior is None:
            self.state = np.zeros(like.shape, np.uint8, order="F")
        else:
            self.state = np.where(np.asarray(prior, bool), OCCUPIED, FREE).astype(
                np.uint8, order="F")
        for cell in (start, goal):
            self.state[tuple(cell)] = FREE
        #: the known map as the planners count it, changed in place by :meth:`observe`
        self.space = Space(like.with_occupancy(self.occupancy()), cost=cost, corner=corner)
        self.start = self.space.check_cell("start", start)
        self.goal = self.space.check_cell("goal", goal)
        self.goal_flat = self.space.to_flat(self.goal)

    # -------------------------------------------------------------- the planners' view
    grid = property(lambda self: self.space.grid, doc="The known map as a grid.")
    cost = property(lambda self: self.space.cost, doc="The cost model W = L + k·h.")
    corner = property(lambda self: self.space.corner, doc="The corner rule.")
    blocked = property(lambda self: self.space.blocked,
                       doc="The space's padded flat blocked table (the kernels' layout).")
    move_offsets = property(lambda self: self.space.move_offsets)

    def occupancy(self) -> np.ndarray:
        """The blocked cells as the planners count them (bool, shaped like the grid)."""
        occ = self.state == OCCUPIED
        if self.unknown == "occupied":
            occ |= self.state == UNKNOWN
        return occ

    def tables(self, start) -> object:
        """The kernel tables of the known map now, for a query from ``start`` (a cell) to
        the goal.  Ask again after :meth:`observe`: the space may have replaced its
        ``blocked`` table by a writable copy at its first change."""
        return self.space.tables(self.to_flat(start), self.goal_flat)

    def problem(self, start, *, optimistic: bool = False) -> Problem:
        """The query from ``start`` to the goal on the known map (on :attr:`space`, so it
        follows later changes); ``optimistic`` counts unknown cells as free whatever
        :attr:`unknown`, on a snapshot."""
        if optimistic and self.unknown == "occupied":
            return Problem(self.grid.with_occupancy(self.state == OCCUPIED), start, self.goal,
                           cost=self.cost, corner=self.corner)
        return Problem(self.space, start, self.goal)

    def to_flat(self, cells):
        return self.space.to_flat(cells)

    def from_flat(self, flat) -> np.ndarray:
        return self.space.from_flat(flat)

    # ------------------------------------------------------------------- changes
    def observe(self, cells, occupied) -> np.ndarray:
        """Record that ``cells`` ``(n, 3)`` were seen, occupied where ``occupied``; update
        :attr:`space`; return the ``(m, 3)`` cells whose state in it changed."""
        cells = np.asarray(cells, np.int64).reshape(-1, 3)
        now = np.asarray(occupied, bool).reshape(-1)
        self.state[cells[:, 0], cells[:, 1], cells[:, 2]] = np.where(now, OCCUPIED, FREE)
        # Space.update copies the occupancy, so it is called only when a cell changes
        moved = self.blocked[self.to_flat(cells)] != now
        if not moved.any():
            return np.zeros((0, 3), np.int64)
        return self.space.update(occupied=cells[moved & now], free=cells[moved & ~now])

    def set_cells(self, cells, occupied: bool) -> np.ndarray:
        """Mark ``cells`` known occupied or free (a scripted change the UAV is told of);
        returns the cells whose state in :attr:`space` changed."""
        cells = np.asarray(cells, np.int64).reshape(-1, 3)
        return self.observe(cells, np.full(len(cells), bool(occupied)))
