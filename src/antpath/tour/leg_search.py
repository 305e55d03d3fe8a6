"""The leg searches of a tour run on threads, a slice at a time.

Each job is one exact search on a space's tables: a Dijkstra from a waypoint to a set of
targets (a row of the leg matrix) or an A* from one waypoint to another (one leg).  The
compiled kernel (:func:`antpath._kernels.search_slice`) releases the GIL and returns every
:data:`SLICE` expansions, so between two slices a thread looks at the clock (a time
limit), at a stop request (another job failed, the caller was interrupted) -- and stops
within a fraction of a second instead of finishing a search that may take minutes.

The threads are daemon threads: a command interrupted by Ctrl-C exits at once, without
waiting for a search that nobody will read (a ``ThreadPoolExecutor``'s threads are joined
when the interpreter exits, which kept ``antpath tour`` running for minutes after Ctrl-C).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .. import _kernels
from ..errors import InvalidParameterError
from ..space import KEPT_ARRAYS, Space, fresh_search_arrays

__all__ = ["SLICE", "Job", "LegTimeLimit", "abandon", "begin_search", "octile_bounds",
           "run_jobs"]

#: expansions per slice: about 0.05-0.2 s of one core on a big map
SLICE = 200_000


class LegTimeLimit(InvalidParameterError):
    """The leg searches did not finish within the run's time limit."""


class _Stopped(Exception):
    """A job was stopped between two slices (the run is being abandoned)."""


@dataclass(frozen=True)
class Job:
    """One search: from flat cell ``source`` to the sorted, unique flat ``targets``; A*
    (``heuristic``, one target) or Dijkstra."""

    source: int
    targets: np.ndarray
    heuristic: bool


class _Workspace:
    """One thread's arrays, as long as the space's padded grid: ``state`` (all zero
    between searches) and ``g``; ``arrays`` the whole set when it came from
    :data:`antpath.space.KEPT_ARRAYS` (the process's kept search arrays), to give back."""

    def __init__(self, n: int = 0, *, arrays=None):
        self.arrays = arrays if arrays is not None else fresh_search_arrays(n)
        self.state, self.g = self.arrays[0], self.arrays[1]


def octile_bounds(space: Space, flat_a, flat_b) -> np.ndarray:
    """The consistent lower bound on W from flat cells ``flat_a`` to ``flat_b``
    (broadcast): the octile distance in 26 moves plus the climb it must make -- the bound
    every A* here steers by (``_kernels.grid._lower_bound``, the same operations in the
    same order); it equals the exact leg when nothing is in the way."""
    px, ny, _ = space.padded_shape
    pxy = px * ny
    a, b = np.asarray(flat_a, np.int64), np.asarray(flat_b, np.int64)

    def xyz(p):
        return p % px, (p // px) % ny, p // pxy
    (ax, ay, az), (bx, by, bz) = xyz(a), xyz(b)
    d = np.sort(np.abs(np.stack(np.broadcast_arrays(ax - bx, ay - by, az - bz))), axis=0)
    c, m, big = d[0].astype(float), d[1].astype(float), d[2].astype(float)
    octile = 1.7320508075688772 * c + 1.4142135623730951 * (m - c) + (big - m)
    dz = (bz - az).astype(float)
    cost = space.cost
    climb = np.abs(dz) if cost.climb == "abs" else np.maximum(dz, 0.0)
    return (octile + cost.climb_weight * climb) * space.grid.cell_size


def begin_search(space: Space, job: Job, ws: _Workspace):
    """A search's own arrays, its start pushed: ``(out, hf, hg, hn, touched, counters)``
    for :func:`antpath._kernels.search_slice`."""
    out = np.full(job.targets.shape[0], np.inf)
    touched = np.empty(1024, np.int64)
    hf, hg, hn = np.empty(1024), np.empty(1024), np.empty(1024, np.int64)
    ws.g[job.source] = 0.0
    ws.state[job.source] = 1
    touched[0] = job.source
    hf[0] = float(octile_bounds(space, job.source, job.targets[0])) if job.heuristic else 0.0
    hg[0], hn[0] = 0.0, job.source
    counters = np.array([1, 1, job.targets.shape[0], 0, 0, 0], np.int64)
    return out, hf, hg, hn, touched, counters


def abandon(state: np.ndarray, touched: np.ndarray, counters: np.ndarray) -> None:
    """Leave ``state`` all zero after a search stopped before it was done."""
    state[touched[:counters[1]]] = 0
    counters[1] = 0


def _search(space: Space, job: Job, ws: _Workspace, should_stop) -> tuple[np.ndarray, int]:
    tables = space.tables(job.source, int(job.targets[0]))
    args = (*space.bound_terms, job.heuristic, job.targets, ws.state, ws.g)
    out, hf, hg, hn, touched, counters = begin_search(space, job, ws)
    while True:
        hf, hg, hn, touched = _kernels.search_slice(tables, *args, out, hf, hg, hn, touched,
                                                    counters, SLICE)
        if counters[5]:
            return out, int(counters[3])
        if should_stop():
            abandon(ws.state, touched, counters)
            raise _Stopped


def run_jobs(space: Space, jobs: Sequence[Job], *, workers: int,
             deadline: float | None = None, progress: Callable[[int], None] | None = None,
             stop_when: Callable[[int, np.ndarray], bool] | None = None,
             ) -> tuple[list, int]:
    """Run ``jobs`` on up to ``workers`` threads; returns ``(results, expanded)``.

    ``results[i]`` is job i's array of target costs (``inf`` where unreachable), or None
    for a job never finished because ``stop_when(i, costs)`` returned True for an earlier
    result (e.g. a waypoint found unreachable: the rest is moot).  ``progress(1)`` is
    called after each job, in whichever thread ran it.  ``deadline`` is a
    ``time.perf_counter()`` value.

    Raises
    ------
    LegTimeLimit
        When the deadline passes first (the unfinished searches are stopped).
    """
    if not jobs:
        return [], 0
    queue = _Queue(space, jobs, deadline, progress, stop_when)
    n = max(1, min(int(workers), len(jobs)))
    if n == 1:
        queue.work()
    else:
        threads = [threading.Thread(target=queue.work, name=f"antpath-legs-{k}", daemon=True)
                   for k in range(n)]
        try:
            for t in threads:
                t.start()
            for t in threads:
                while t.is_alive():
                    t.join(0.1)
        finally:  # an interrupt in the caller's thread: the searches stop at their next slice
            queue.stop.set()
    if queue.errors:
        raise queue.errors[0]
    if queue.late:
        done = sum(r is not None for r in queue.results)
        raise LegTimeLimit(f"the leg searches did not finish within the time limit "
                           f"({done} of {len(jobs)} searches done)")
    return queue.results, int(queue.expanded)


def longest_first(space: Space, jobs: Sequence[Job]) -> list[int]:
    """The order in which threads claim ``jobs``: the farthest first (by the lower bound
    from the source to its farthest target -- a Dijkstra row runs until that one is
    settled --, ties in job order), so that no thread is left with a long search when the
    others have nothing more to take."""
    if len(jobs) < 2:
        return list(range(len(jobs)))
    sources = np.fromiter((j.source for j in jobs), np.int64, len(jobs))
    firsts = np.fromiter((j.targets[0] for j in jobs), np.int64, len(jobs))
    reach = octile_bounds(space, sources, firsts)
    for i, j in enumerate(jobs):
        if j.targets.shape[0] > 1:
            reach[i] = float(octile_bounds(space, j.source, j.targets).max())
    return np.argsort(-reach, kind="stable").tolist()


class _Queue:
    """The jobs of one :func:`run_jobs` call, claimed one at a time by its threads
    (:meth:`work`), with what they share: the results, the count of expansions, the stop
    request and the first error."""

    def __init__(self, space: Space, jobs: Sequence[Job], deadline, progress, stop_when):
        self.space, self.jobs, self.deadline = space, jobs, deadline
        self.progress, self.stop_when = progress, stop_when
        self.results: list = [None] * len(jobs)
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.next, self.expanded, self.late = 0, 0, False
        self.errors: list[BaseException] = []
        self.order = longest_first(space, jobs)

    def should_stop(self) -> bool:
        """Whether the searches stop now: a stop was asked, or the deadline passed."""
        if self.stop.is_set():
            return True
        if self.deadline is not None and time.perf_counter() > self.deadline:
            self.late = True
            self.stop.set()
            return True
        return False

    def work(self) -> None:
        """One thread's share: the next unclaimed job until none is left or a stop is
        asked (a failed job asks for one, after keeping its error).  The thread's arrays
        are borrowed from the process's kept search arrays and given back when it is done
        -- unless a search failed, which may have left them dirty."""
        ws = _Workspace(arrays=KEPT_ARRAYS.borrow(self.space.blocked.shape[0]))
        while self._one(ws):
            pass
        if not self.errors:
            KEPT_ARRAYS.give_back(ws.arrays)

    def _one(self, ws: _Workspace) -> bool:
        """Claim and run the next job on ``ws``; False when there is nothing left to do."""
        with self.lock:
            k = self.next
            self.next += 1
        if k >= len(self.jobs) or self.should_stop():
            return False
        i = self.order[k]
        try:
            out, expanded = _search(self.space, self.jobs[i], ws, self.should_stop)
        except _Stopped:
            return False
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self.errors.append(exc)
            self.stop.set()
            return False
        self.results[i] = out
        with self.lock:
            self.expanded += expanded
        if self.stop_when is not None and self.stop_when(i, out):
            self.stop.set()
        if self.progress is not None:
            self.progress(1)
        return True
