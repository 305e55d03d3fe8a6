"""Exact legs between waypoints: the leg-cost matrix and the flown legs' paths.

Three ways to the same exact costs (``strategy``), chosen by the work they take:

``dijkstra``
    Row ``a`` is one Dijkstra from waypoint ``a`` that stops once every later waypoint is
    settled.  It settles most of the map per row when the waypoints are spread out, but
    serves every pair of a row at once: best when the waypoints are dense or the map is a
    maze, where an A* explores as much as a Dijkstra.
``astar``
    One A* per unordered pair.  On a mostly open map an A* between two waypoints settles
    a thin tube around the straight line -- on Moving AI's Complex a few thousand cells
    against the seven million of a Dijkstra row.
``candidates``
    A* only for each waypoint's :data:`CANDIDATES` nearest (by the octile lower bound);
    every other leg starts as that lower bound and is made exact only when a tour uses it
    (lazy evaluation, as LKH's candidate sets): see :func:`antpath.tour.plan_tour`.
``auto``
    First A* for up to :data:`PROBE` legs of the first waypoint.  When candidates would
    leave legs out (more than :data:`CANDIDATES` + 1 nodes) and those legs cost at most
    :data:`TIGHT_BOUNDS` times their lower bounds (an open map, where the bounds that stand
    in for legs are close), ``candidates``; else the full matrix, by A* when the probe's
    mean expansions times the pairs left are fewer than a Dijkstra row over the map's free
    cells per waypoint, else by Dijkstra rows.  The matrix records which ran
    (:attr:`LegMatrix.strategy`) and the probe's numbers.

Under the climb weight the cost of a -> b (ascent charged) is not that of b -> a, so the
matrix is asymmetric; one search per unordered pair gives both (see :meth:`LegMatrix._set`).
The searches run on threads, a slice at a time (:mod:`.leg_search`), so a time limit or an
interrupt stops them within a fraction of a second.  A leg's path is an A* query on the
same tables (:func:`antpath._kernels.best_first_search`), and its cost is the matrix's.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from .. import _kernels
from ..cores import thread_cap
from ..errors import InvalidParameterError, InvalidProblemError
from ..space import Space
from ..validate import PathInvalid
from .colony import MAX_WORKERS, default_workers
from .leg_search import Job, LegTimeLimit, octile_bounds, run_jobs

__all__ = ["CANDIDATES", "LegMatrix", "LegTimeLimit", "STRATEGIES",
           "check_waypoints", "leg_matrix", "leg_path"]

STRATEGIES = ("auto", "dijkstra", "astar", "candidates")
#: nearest waypoints (by the lower bound) whose legs ``candidates`` computes up front
CANDIDATES = 10
#: A* legs from the first node with which ``auto`` sizes up the map
PROBE = 16
#: ``auto`` takes candidate legs when the probe's exact legs cost at most this many times
#: their lower bounds (an open map: the bounds that stand in for legs are close to them)
TIGHT_BOUNDS = 1.25


class LegMatrix:
    """Leg costs between the nodes of a tour (``costs[a, b]``: a -> b) on one space, which
    of them are exact, and the time and work they took.

    ``exact[a, b]`` is False where ``costs[a, b]`` is still the octile lower bound (only
    with the ``candidates`` strategy); :meth:`make_exact` searches such legs.
    """

    def __init__(self, space: Space, cells: np.ndarray, names, *, workers: int,
                 strategy: str, requested: str, deadline: float | None = None,
                 progress: Callable[[int, int], None] | None = None):
        self.space = space
        self.cells = cells
        self.names = list(names)
        self.flat = space.to_flat(cells).reshape(-1).astype(np.int64)
        self.workers = workers
        self.strategy = strategy
        self.requested = requested
        self.deadline = deadline
        self.elapsed_s = 0.0
        self.expanded = 0
        self.searches = 0
        self.probe: dict | None = None
        self._progress = progress
        self._done = self._total = 0
        self._lock = threading.Lock()
        n = len(cells)
        grid, cost = space.grid, space.cost
        self.costs = octile_bounds(space, self.flat[:, None], self.flat[None, :])
        self.exact = self.flat[:, None] == self.flat[None, :]  # a cell to itself: 0
        self.costs[self.exact] = 0.0
        self._z = cells[:, 2].astype(float) * grid.cell_size if n else np.zeros(0)
        self._k = cost.climb_weight if cost.climb == "ascent" else 0.0

    @property
    def symmetric(self) -> bool:
        return bool(np.array_equal(self.costs, self.costs.T))

    @property
    def complete(self) -> bool:
        """Every leg exact."""
        return bool(self.exact.all())

    def stats(self) -> dict:
        """What the record says about the legs."""
        n = len(self.cells)
        pairs = n * (n - 1) // 2
        bound = int((~self.exact).sum())
        out = {"strategy": self.strategy, "requested": self.requested,
               "searches": self.searches, "pairs": pairs, "lower_bound_legs": bound,
               "exact_legs": n * (n - 1) - bound, "workers": self.workers}
        if self.probe is not None:
            out["probe"] = self.probe
        return out

    # ------------------------------------------------------------------ progress
    def _grow_total(self, k: int) -> None:
        self._total += k
        if self._progress is not None:
            self._progress(self._done, self._total)

    def _advance(self, k: int) -> None:
        with self._lock:
            self._done += k
            if self._progress is not None:
                self._progress(self._done, self._total)

    # ------------------------------------------------------------------ searches
    def _set(self, a: int, b: int, w: float) -> None:
        """The exact W(a -> b) and, from it, W(b -> a).

        Legality is symmetric, and a path reversed keeps its length L while its ascent
        becomes its descent, ascent - descent being the net climb dz of any path from a to
        b; so W(b -> a) = W(a -> b) - k dz cell_size under "ascent" and W(b -> a) =
        W(a -> b) under "abs": one search per pair suffices.
        """
        self.costs[a, b] = w
        self.costs[b, a] = w - self._k * (self._z[b] - self._z[a])
        self.exact[a, b] = self.exact[b, a] = True

    def _run(self, jobs, stop_when=None):
        self._grow_total(len(jobs))
        results, expanded = run_jobs(self.space, jobs, workers=self.workers,
                                     deadline=self.deadline, progress=self._advance,
                                     stop_when=stop_when)
        self.expanded += expanded
        self.searches += sum(r is not None for r in results)
        return results

    def make_exact(self, pairs) -> int:
        """Search the legs ``pairs`` ((a, b) node pairs; either direction) not yet exact,
        one A* per unordered pair; returns how many were searched.

        Raises
        ------
        InvalidProblemError
            When some node cannot reach another (walled in), naming it.
        LegTimeLimit
            When the deadline passes first.
        """
        todo = sorted({(min(a, b), max(a, b)) for a, b in pairs if not self.exact[a, b]})
        if not todo:
            return 0
        t0 = time.perf_counter()
        jobs = [Job(int(self.flat[a]), np.array([self.flat[b]], np.int64), True)
                for a, b in todo]
        results = self._run(jobs, stop_when=lambda i, out: not np.isfinite(out[0]))
        for (a, b), out in zip(todo, results, strict=True):
            if out is not None and np.isfinite(out[0]):
                self._set(a, b, float(out[0]))
        if any(out is not None and not np.isfinite(out[0]) for out in results):
            self._walled_in()
        self.elapsed_s += time.perf_counter() - t0
        return len(todo)

    def _dijkstra_rows(self, rows) -> None:
        """Row ``i`` for each ``i`` of ``rows``: one Dijkstra to the waypoints after it."""
        flat = self.flat
        jobs, later = [], []
        for i in rows:
            targets = np.unique(flat[i + 1:])
            later.append(targets)
            jobs.append(Job(int(flat[i]), targets, False))
        for i, targets, dist in zip(rows, later, self._run(jobs), strict=True):
            row = dist[np.searchsorted(targets, flat[i + 1:])]
            for j, w in zip(range(i + 1, len(flat)), row, strict=True):
                if flat[j] != flat[i]:
                    self._set(i, j, float(w))

    def _first_row(self) -> np.ndarray:
        """Row 0 to every node, checking that each can be reached (else the one line that
        names the walled-in ones)."""
        targets, where = np.unique(self.flat, return_inverse=True)
        (dist,) = self._run([Job(int(self.flat[0]), targets, False)])
        first = dist[where.reshape(-1)]
        reach = np.isfinite(first)
        if not reach.all():
            n = len(self.flat)
            cut = [i for i in range(n) if not reach[i]]
            if 2 * len(cut) > n:  # the first one is the one walled in
                cut = [i for i in range(n) if reach[i]]
            what = ", ".join(f"{self.names[i]} ({_fmt(self.cells[i])})" for i in cut)
            raise InvalidProblemError(f"unreachable: {what} cannot be reached from the "
                                      f"other waypoints (walled in)")
        return first

    def _walled_in(self) -> None:
        """An A* found a pair that cannot reach each other: name who is walled in."""
        self._first_row()
        raise PathInvalid("an A* leg found no path where the Dijkstra from the first "
                          "waypoint reaches every waypoint")

    # ------------------------------------------------------------------ strategies
    def candidate_pairs(self, k: int = CANDIDATES) -> list[tuple[int, int]]:
        """Each node's ``k`` nearest by the lower bound (both directions counted)."""
        n = len(self.flat)
        near = self.costs + self.costs.T
        np.fill_diagonal(near, np.inf)
        k = min(k, n - 1)
        idx = np.argsort(near, axis=1, kind="stable")[:, :k]
        return sorted({(min(a, int(b)), max(a, int(b))) for a in range(n) for b in idx[a]})

    def _auto(self, candidates: int) -> None:
        """Probe with A* from the first node, then choose (see the module docstring)."""
        n = len(self.flat)
        before = self.expanded
        probe = [(0, j) for j in range(1, min(n, PROBE + 1))]
        bounds = np.array([self.costs[a, b] for a, b in probe])
        searched = self.make_exact(probe)
        mean = (self.expanded - before) / max(1, searched)
        exact = np.array([self.costs[a, b] for a, b in probe])
        tightness = float(exact.sum() / bounds.sum()) if bounds.sum() > 0 else 1.0
        left = int((~self.exact).sum()) // 2
        grid = self.space.grid
        free = int(np.prod(grid.shape)) - grid.n_occupied
        rows = [i for i in range(n - 1) if not self.exact[i, i + 1:].all()]
        dijkstra = free * len(rows)
        self.probe = {"astar_pairs": searched, "astar_mean_expanded": mean,
                      "bound_tightness": tightness, "estimated_astar": mean * left,
                      "estimated_dijkstra": dijkstra}
        if n - 1 > candidates and tightness <= TIGHT_BOUNDS:
            self.strategy = "candidates"
            self.make_exact(self.candidate_pairs(candidates))
        elif mean * left <= dijkstra:
            self.strategy = "astar"
            self.make_exact([(a, b) for a in range(n) for b in range(a + 1, n)])
        else:
            self.strategy = "dijkstra"
            self._dijkstra_rows(rows)


def _fmt(cell) -> str:
    return ",".join(str(int(v)) for v in cell)


def check_waypoints(space: Space, cells, names) -> None:
    """Refuse a cell outside the grid or inside an obstacle, naming it."""
    for name, c in zip(names, cells, strict=True):
        space.check_cell(name, tuple(int(v) for v in c))


def leg_matrix(space: Space, cells, names, *, workers: int | None = None,
               strategy: str = "auto", deadline: float | None = None,
               progress: Callable[[int, int], None] | None = None,
               candidates: int = CANDIDATES) -> LegMatrix:
    """Leg costs between ``cells`` under ``space``'s moves, corner rule and cost.

    Parameters
    ----------
    strategy : {"auto", "dijkstra", "astar", "candidates"}
        How the exact legs are searched (module docstring); with ``candidates`` only each
        node's ``candidates`` nearest legs are exact, the rest lower bounds.
    deadline : float, optional
        A ``time.perf_counter()`` value by which the searches must be done.
    progress : callable, optional
        ``progress(done, total)`` after each search (total grows as searches are added).

    Raises
    ------
    InvalidProblemError
        When some cells cannot reach the others (walled in), naming them.
    LegTimeLimit
        When ``deadline`` passes before the searches are done.
    """
    t0 = time.perf_counter()
    if strategy not in STRATEGIES:
        raise InvalidParameterError(f"leg strategy must be one of {', '.join(STRATEGIES)}, "
                                    f"got {strategy!r}")
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    check_waypoints(space, cells, names)
    n = len(cells)
    workers = max(1, min(workers or default_workers(), thread_cap() or MAX_WORKERS,
                         max(1, n * (n - 1) // 2)))
    chosen = strategy
    legs = LegMatrix(space, cells, names, workers=workers, strategy=chosen,
                     requested=strategy, deadline=deadline, progress=progress)
    if n > 1:
        if chosen == "dijkstra":
            first = legs._first_row()
            for j in range(1, n):
                if legs.flat[j] != legs.flat[0]:
                    legs._set(0, j, float(first[j]))
            legs._dijkstra_rows(list(range(1, n - 1)))
        elif chosen == "astar":
            legs.make_exact([(a, b) for a in range(n) for b in range(a + 1, n)])
        elif chosen == "candidates":
            legs.make_exact(legs.candidate_pairs(candidates))
        else:
            legs._auto(candidates)
    legs.elapsed_s = time.perf_counter() - t0
    return legs


def leg_path(space: Space, a, b) -> np.ndarray:
    """An optimal path from cell ``a`` to cell ``b`` (A*), shape (n, 3)."""
    tables = space.tables(space.to_flat(a), space.to_flat(b))
    flat, _, _ = _kernels.best_first_search(tables, *space.bound_terms, True,
                                            *space.search_arrays())
    return space.from_flat(flat).reshape(-1, 3)
