"""The colony kernel's floor for ``benchmarks/aco.py``: one thread weighing the 26 candidates
of an open cell and drawing one (eqs. 4-5) in a compiled loop."""

from __future__ import annotations

import math
import time

import numpy as np

import antpath as ap

ALPHA, BETA = 1.0, 5.0  # Table 1


def weighing_floor(problem, reps: int = 200_000) -> float:
    """Seconds to weigh the 26 candidates of an open cell and draw one (eqs. 4-5): the
    least one ant step can cost in the kernel."""
    from numba import njit

    from antpath import _kernels
    from antpath.colony.visibility import visibility_table

    @njit(cache=False, _nrt=False)  # as the colony's walk is compiled
    def loop(tables, pheromone, rule, ws, u, at, goal_at, reps):
        acc = 0
        state = np.uint64(1)
        for k in range(reps):
            n = _kernels.candidate_weights(tables, pheromone, rule, ws, u, at, goal_at, k + 1,
                                           ws.moves, ws.weights, None)
            i, state = _kernels.choose(ws.weights, n, rule.q0, state)
            acc += i
        return acc

    open_map = ap.Problem(ap.VoxelGrid(np.zeros((9, 9, 9), bool)), (4, 4, 4), (8, 8, 8))
    eta, log = visibility_table(open_map.grid.shape, 1.0, ALPHA, BETA)
    rule = _kernels.TourRule(alpha=ALPHA, eta_pow_by_d2=eta, log_weights=log, q0=0.5,
                             max_steps=1, backtrack=True, local_xi=0.0, local_tau0=0.0)
    size = _kernels.tabu_size(8)
    ws = _kernels.Workspace(np.empty(size, np.int64), np.zeros(size, np.int64),
                            np.zeros(open_map.blocked.shape[0], np.uint32),
                            np.empty(1, np.int64), np.empty(1, np.int64),
                            np.empty(26, np.int64), np.empty(26))
    # padded coordinates, as an ant carries them (the grid has a border of one cell)
    args = (open_map.tables, _kernels.new_pheromone(1.0), rule, ws,
            open_map.to_flat((4, 4, 4)), (5, 5, 5), (9, 9, 9))
    loop(*args, 10)
    best = math.inf
    for _ in range(5):
        t = time.perf_counter()
        loop(*args, reps)
        best = min(best, (time.perf_counter() - t) / reps)
    return best
