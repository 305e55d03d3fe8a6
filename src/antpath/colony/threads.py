"""How many threads a colony run walks its ants on (docs/architecture.md, "Threads")."""

from __future__ import annotations

import numpy as np

from .. import _kernels
from ..cores import Pace
from ..problem import Problem

__all__ = ["PARALLEL_MIN_S", "prior_iteration_s", "walkers"]

#: An iteration's ants walk on several threads only when walking them on one takes at least
#: this long: waking the sleeping threads and meeting them again costs tens of microseconds
#: (benchmarks/busy.py), and on lab an iteration is about that much work.
PARALLEL_MIN_S = 1.5e-4
#: one thread's time per ant move before a run has measured its own (Moving AI Complex)
PRIOR_S_PER_MOVE = 2.5e-7


def prior_iteration_s(problem: Problem, ants: int) -> float:
    """A first guess at one thread's time for an iteration: every ant walks the
    straight-line distance (in moves) at :data:`PRIOR_S_PER_MOVE`."""
    a, b = np.asarray(problem.start), np.asarray(problem.goal)
    return ants * max(1, int(np.abs(a - b).max())) * PRIOR_S_PER_MOVE


def walkers(shares: bool, ants: int, iteration_s: float, fixed: int | None) -> Pace:
    """How many threads each compiled call of a run walks its ants on.

    One, unless the colony lets ants walk in shares (no local update, not every ant
    depositing), an iteration is worth it (:data:`PARALLEL_MIN_S` of one thread's time,
    first ``iteration_s``, then measured call by call) and other cores are free right now
    (:class:`antpath.cores.Pace`; at most numba's threads in this thread and one per ant).
    ``fixed`` forces a count.  The choice changes no result: each tour depends on its ant's
    seed alone.
    """
    return Pace(PARALLEL_MIN_S, lambda: _kernels.worker_count(ants), round_s=iteration_s,
                fixed=fixed if shares else 1)
