"""How many threads a colony run walks its ants on (docs/architecture.md, "Threads")."""

from __future__ import annotations

import numpy as np

from .. import _kernels
from ..cores import Pace
from ..problem import Problem

__all__ = ["PARALLEL_MIN_S", "PRIOR_S_PER_MOVE", "borderline", "prior_iteration_s",
           "walkers"]

#: An iteration's ants walk on several threads only when walking them on one takes at least
#: this long: the threads are woken and met again at every iteration.  With
#: :data:`PRIOR_S_PER_MOVE` that is 800 ant moves an iteration; by the runs' own move
#: counter lab's iterations are 250-700 (one thread) and Moving AI Complex's 1,100-4,600,
#: where benchmarks/busy.py shows two threads paying on an idle machine.
PARALLEL_MIN_S = 2e-4
#: one thread's time per ant move (``paper`` on Moving AI Complex).  An iteration's work is
#: counted in moves -- guessed from the straight-line distance, then counted by the run --
#: and priced at this, not timed: a busy machine stretches wall time, and a run's choice
#: would then depend on it (a colony with a callback makes a call per iteration, whose
#: Python overhead timed as work sent lab runs to two threads).
PRIOR_S_PER_MOVE = 2.5e-7


def prior_iteration_s(problem: Problem, ants: int) -> float:
    """A first guess at one thread's time for an iteration: every ant walks the
    straight-line distance (in moves) at :data:`PRIOR_S_PER_MOVE`."""
    a, b = np.asarray(problem.start), np.asarray(problem.goal)
    return ants * max(1, int(np.abs(a - b).max())) * PRIOR_S_PER_MOVE


def borderline(iteration_s: float) -> bool:
    """Whether a guess at an iteration's work is close enough below
    :data:`PARALLEL_MIN_S` (within a factor 2) that the run may yet go to threads: a
    warm-up then compiles the parallel kernel too, and the run measures one iteration
    before it chooses."""
    return PARALLEL_MIN_S / 2 <= iteration_s < PARALLEL_MIN_S


def walkers(shares: bool, ants: int, iteration_s: float, fixed: int | None) -> Pace:
    """How many threads each compiled call of a run walks its ants on.

    One, unless the colony lets ants walk in shares (no local update, not every ant
    depositing), an iteration is worth it (:data:`PARALLEL_MIN_S` of one thread's time,
    first ``iteration_s``, then counted in moves call by call) and other cores are free now
    (:class:`antpath.cores.Pace`; at most numba's threads in this thread and one per ant).
    ``fixed`` forces a count.  The choice changes no result: each tour depends on its ant's
    seed alone.
    """
    return Pace(PARALLEL_MIN_S, lambda: _kernels.worker_count(ants), round_s=iteration_s,
                fixed=fixed if shares else 1)
