"""The ants' scratch space: what the workers of a colony run write as they walk."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _kernels

if TYPE_CHECKING:  # the kernels' named tuples, for annotations; numba loads on first use
    from .._kernels import Crew, Tours
    from ..problem import Problem

__all__ = ["new_crew"]


def new_crew(problem: Problem, stack: int, ants: int, workers: int,
              crossed: int) -> tuple[Crew, Tours]:
    """The ants' scratch space for ``workers`` threads (a tour stack of ``stack`` cells each,
    room for ``crossed`` edges for the local update) and the store of an iteration's
    tours."""
    mask = problem.space.move_mask  # kept with the map, across runs and queries
    size = _kernels.tabu_size(stack, problem.blocked.shape[0])
    crew = _kernels.Crew(tabu_cells=np.empty((workers, size), np.int64),
                tabu_stamps=np.zeros((workers, size), np.int64), move_mask=mask,
                cells=np.empty((workers, stack), np.int64),
                dirs=np.empty((workers, stack), np.int64),
                # rows padded past a cache line: each thread writes its own row at every step
                moves=np.empty((workers, 26 + 8), np.int64),
                weights=np.empty((workers, 26 + 8), np.float64),
                best_cells=np.empty((workers, stack), np.int64),
                best_dirs=np.empty((workers, stack), np.int64),
                best_ant=np.empty(workers, np.int64), lengths=np.empty(ants, np.int64),
                steps=np.zeros(ants, np.int64), crossed=np.empty(crossed, np.int64),
                ticket=np.zeros(8, np.int64))
    tours = _kernels.Tours(cells=np.empty(1024, np.int64), dirs=np.empty(1024, np.int64),
                  offsets=np.zeros(ants + 1, np.int64), reached=np.zeros(ants, np.bool_),
                  costs=np.empty(ants, np.float64))
    return crew, tours
