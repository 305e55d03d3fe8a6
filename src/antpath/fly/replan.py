"""The exact replanners of a flight: D* Lite (incremental) and A* repeated from scratch.

Both answer ``plan(start, changed)``: the UAV is at ``start`` and the cells ``changed``
(``(n, 3)``) changed their blocked state in the :class:`~antpath.fly.known.KnownMap` since
the previous call; the answer is a :class:`Plan` from ``start`` to the goal on the known map
as it is now.  :class:`DStarLite` keeps its search between calls and repairs it; the
:class:`RepeatedAStar` baseline ignores ``changed`` and searches again.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _kernels
from ..space import MOVES
from .known import KnownMap

__all__ = ["Plan", "DStarLite", "RepeatedAStar", "warm_up"]

_WARM = []
_NONE = np.empty(0, np.int64)


@dataclass(frozen=True)
class Plan:
    """One replan's answer: the path (``(n, 3)`` cells, empty if none), its cost W on the
    known map (``inf`` if none), the cells the search expanded and its wall time."""

    path: np.ndarray
    cost: float
    expanded: int
    seconds: float

    @property
    def found(self) -> bool:
        return len(self.path) > 0


class DStarLite:
    """D* Lite on the known map, searching from the goal (see :mod:`antpath._kernels.dstar`).

    Its state holds values only for the cells the searches touched (a hash map to slots),
    so a flight on a large map pays memory for what it reaches; ``capacity`` is the room
    it starts with.

    Examples
    --------
    >>> import numpy as np
    >>> from antpath import VoxelGrid
    >>> from antpath.fly import KnownMap
    >>> grid = VoxelGrid(np.zeros((5, 5, 1), bool))
    >>> known = KnownMap(grid, (0, 0, 0), (4, 0, 0))
    >>> d = DStarLite(known)
    >>> round(d.plan((0, 0, 0), np.empty((0, 3), int)).cost, 6)
    4.0
    >>> wall = known.set_cells([(2, 0, 0), (2, 1, 0), (2, 2, 0), (2, 3, 0)], occupied=True)
    >>> round(d.plan((0, 0, 0), wall).cost, 6)    # around the wall's end at y = 4
    10.828427
    """

    name = "dstar"

    def __init__(self, known: KnownMap, *, bits: int | None = None, capacity: int = 1024):
        self.known = known
        #: the cells the state has room for before its arrays first grow (they double)
        self.capacity = int(capacity)
        #: the quantum of the search is 2**-bits cells (see antpath._kernels.dstar)
        self.bits = bits if bits is not None else _kernels.precision_bits(
            known.space.shape, known.cost.climb_weight)
        self.rebuilds = 0
        self._state = self._fresh(known.to_flat(known.start))

    def _fresh(self, start_flat: int):
        k = self.known.cost
        return _kernels.new_dstar(start_flat, self.known.goal_flat, MOVES, k.climb_weight,
                                  k.climb == "abs", self.bits, self.capacity)

    def plan(self, start, changed: np.ndarray) -> Plan:
        t0 = time.perf_counter()
        known = self.known
        tables = known.tables(start)   # the space's blocked table as it is now
        flat = tables.start
        changed = np.asarray(changed, np.int64).reshape(-1, 3)
        cells = known.to_flat(changed) if len(changed) else _NONE
        self._state, _, path, cost, expanded = _kernels.dstar_replan(
            tables, self._state, flat, cells)
        while self._state.floats[6] >= _kernels.EXACT_LIMIT:
            # a key left the range of exact integers: start again with coarser quanta
            over = math.ceil(math.log2(self._state.floats[6] / _kernels.EXACT_LIMIT)) + 2
            self.bits -= over
            self.rebuilds += 1
            self._state = self._fresh(flat)
            self._state, _, path, cost, more = _kernels.dstar_replan(
                tables, self._state, flat, _NONE)
            expanded += more
        seconds = time.perf_counter() - t0
        return Plan(path, float(cost), int(expanded), seconds)


class RepeatedAStar:
    """A* from scratch on the known map at every replan: the yardstick D* Lite must match
    (in cost) and beat (in time)."""

    name = "astar"

    def __init__(self, known: KnownMap):
        self.known = known

    def plan(self, start, changed: np.ndarray) -> Plan:
        t0 = time.perf_counter()
        space = self.known.space
        # the space's search arrays, as every A* query of the library: on a big map they
        # are kept for the process, so a flight does not page in fresh map-sized arrays
        flat, cost, expanded = _kernels.best_first_search(
            self.known.tables(start), *space.bound_terms, True, *space.search_arrays())
        seconds = time.perf_counter() - t0
        cost = float(cost) if len(flat) else math.inf
        return Plan(self.known.from_flat(flat).reshape(-1, 3), cost, int(expanded), seconds)


def warm_up() -> None:
    """Load (or compile) the replanners' and the sensor's kernels once, on a 3x3x1 map, so
    that a flight's recorded planner times do not include it."""
    if _WARM:
        return
    from ..grid import VoxelGrid
    from .sensor import Sensor
    grid = VoxelGrid(np.zeros((3, 3, 1), bool))
    known = KnownMap(grid, (0, 0, 0), (2, 2, 0))
    d = DStarLite(known)
    d.plan((0, 0, 0), np.empty((0, 3), np.int64))
    d.plan((1, 1, 0), known.set_cells([(1, 0, 0)], True))
    RepeatedAStar(known).plan((0, 0, 0), np.empty((0, 3), np.int64))
    Sensor(2.0).sense(grid.padded_blocked(), 5, 25, 31, (1.0, 0.0), 1.0)
    _WARM.append(True)
