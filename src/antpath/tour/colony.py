"""The ordering colony: ants on the waypoint graph, composed of the path colony's rules.

One iteration (Dorigo & Gambardella 1997; Stützle & Hoos 2000):

========================================  ==================================================
step                                      where
========================================  ==================================================
choice ``tau**α eta**β``, eta = 1/cost     :meth:`TourColony.solve` (:class:`Transition`)
each ant builds a tour (eqs. 4-5), ACS     :func:`antpath._kernels.construct_tour`
local update on crossed legs (eq. 6)       (:class:`LocalUpdate`)
local search on every ant's tour           :func:`antpath._kernels.local_search` (2-opt +
                                           Or-opt; direction-keeping Or-opt when asymmetric)
evaporation and deposit (eqs. 7-9)         :func:`_global_update` (:class:`GlobalUpdate`)
MAX-MIN bounds and restart                 :func:`_global_update` (:class:`MaxMinBounds`)
stop                                       :class:`StopRule`
========================================  ==================================================

Ants run on several threads (the kernels release the GIL); each ant's tour depends on its
seed alone, and the seeds come from the run's seed, so a run is reproducible whatever the
number of threads -- unless it is stopped by ``time_limit``.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, replace

import numpy as np

from .. import _kernels
from ..colony.rules import GlobalUpdate, LocalUpdate, MaxMinBounds, StopRule, Transition
from ..cores import Pace, free_cores, usable_cores
from ..errors import InvalidParameterError
from .heldkarp import cost_matrix, held_karp
from .ordering import Ordering

__all__ = ["TourColony", "TOUR_PRESETS", "candidate_lists"]


def candidate_lists(dist: np.ndarray, size: int) -> np.ndarray:
    """Each node's ``size`` nearest others (by ``dist[a, c] + dist[c, a]``), nearest first."""
    n = dist.shape[0]
    size = max(1, min(size, n - 1))
    sym = dist + dist.T
    key = sym.copy()
    np.fill_diagonal(key, np.inf)
    nn = np.argsort(key, axis=1, kind="stable")[:, :size]
    return np.ascontiguousarray(nn, dtype=np.int64)


#: an iteration's ants go to several threads only when one thread takes this long on them
#: (``cores.Pace``): a Python thread pool's round costs more than numba's, so the bar is
#: higher than the path colony's (a setting, not measured)
PARALLEL_MIN_S = 1e-3


def _default_workers() -> int:
    """The threads a tour's parallel work may use: the cores free now, at most 8."""
    return free_cores(limit=8)


@dataclass(frozen=True)
class TourColony:
    """An ACS / MAX-MIN ant colony for closed tours over a cost matrix, with local search.

    The constructor only stores its arguments; :meth:`solve` runs it.

    Parameters
    ----------
    ants : int
        Ants per iteration m.
    transition : Transition
        α, β (eta = 1 / leg cost) and the greedy share q0 (eqs. 4-5).
    local_update : LocalUpdate or None
        ACS's local update (eq. 6); ants then run one after the other.
    global_update : GlobalUpdate
        Persistence ρ (eq. 7), deposit Q / W (``ant_cycle``) or Q (``ant_density``), and
        who deposits.
    bounds : MaxMinBounds or None
        MAX-MIN bounds, tau_max = Q / ((1 - ρ) W_best), tau_min from p_best with
        ``branching`` the mean choices per step, and the restart after ``reinit_after``
        iterations without improvement.
    stop : StopRule
    candidates : int
        Length of each node's candidate list (construction and local search).
    local_search : bool
        2-opt + Or-opt on every ant's tour (direction-keeping Or-opt when asymmetric).
    max_segment : int
        Longest segment Or-opt moves.
    best_every : int or None
        With ``depositors="iteration_best"``, the best-so-far tour deposits instead every
        this many iterations (Stützle & Hoos' schedule, simplified).
    workers : int or None
        Threads the ants run on; ``None``: as many as pay -- one while an iteration is
        shorter than :data:`PARALLEL_MIN_S`, else the cores free now (up to 8).
    """

    ants: int = 20
    transition: Transition = Transition(alpha=1.0, beta=2.0, q0=0.0)
    local_update: LocalUpdate | None = None
    global_update: GlobalUpdate = GlobalUpdate(rho=0.8, q=1.0, depositors="iteration_best")
    bounds: MaxMinBounds | None = MaxMinBounds(p_best=0.05, branching=10.0, reinit_after=60)
    stop: StopRule = StopRule(iterations=3000, patience=400)
    candidates: int = 20
    local_search: bool = True
    max_segment: int = 3
    best_every: int | None = 5
    workers: int | None = None

    def get_params(self) -> dict:
        return asdict(self)

    def with_stop(self, **changes) -> TourColony:
        """The same colony with some :class:`StopRule` fields changed."""
        return replace(self, stop=replace(self.stop, **changes))

    def _check(self) -> None:
        for name in ("ants", "candidates", "max_segment"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InvalidParameterError(f"tour colony: {name} must be a whole number "
                                            f">= 1, got {v!r}")
        if self.best_every is not None and (not isinstance(self.best_every, int)
                                            or self.best_every < 1):
            raise InvalidParameterError(f"tour colony: best_every must be >= 1 or None, got "
                                        f"{self.best_every!r}")
        if self.global_update.model == "ant_quantity":
            raise InvalidParameterError("tour colony: deposit model ant_quantity is not "
                                        "supported (use ant_cycle or ant_density)")

    def solve(self, dist, *, seed: int | None = None, callback=None) -> Ordering:
        """Find a short closed tour of the cost matrix ``dist``.

        ``callback(iteration, best_cost)`` is called after every iteration; returning
        ``True`` stops the run.
        """
        self._check()
        t0 = time.perf_counter()
        d = cost_matrix(dist)
        n = d.shape[0]
        if n <= 3:
            tour, _ = held_karp(d)
            return Ordering(sequence=tour, cost=float(_kernels.tour_cost(d, tour)),
                            closed=True, method="trivial", elapsed_s=time.perf_counter() - t0)
        symmetric = bool(np.array_equal(d, d.T))
        nn = candidate_lists(d, self.candidates)
        tr, gu, bounds, lu = self.transition, self.global_update, self.bounds, self.local_update
        scale = float(np.mean(d[d > 0])) if np.any(d > 0) else 1.0
        eta_pow = (1.0 / np.maximum(d, 1e-9 * scale)) ** tr.beta
        np.fill_diagonal(eta_pow, 0.0)
        nn_cost = float(_kernels.tour_cost(d, _kernels.nearest_neighbour_tour(d, 0)))
        nn_cost = max(nn_cost, 1e-12)
        if bounds is not None:
            tau_max = bounds.tau_max(gu.q, gu.rho, nn_cost)
            tau_min = bounds.tau_min(tau_max, n)
            tau = np.full((n, n), tau_max)
        else:
            tau_max = tau_min = math.nan
            tau = np.full((n, n), gu.q / (n * nn_cost))
        xi = lu.xi if lu is not None else 0.0
        local_tau0 = (lu.tau0 if lu is not None and lu.tau0 is not None
                      else gu.q / (n * nn_cost))
        rng = np.random.default_rng(seed)
        # the ants of an iteration on the threads that pay (one with a local update, which
        # makes later ants see earlier ones); ``workers`` fixes the count
        limit = min(8 if self.workers is None else self.workers, usable_cores(), self.ants)
        pace = Pace(PARALLEL_MIN_S, lambda: limit,
                    fixed=1 if xi > 0 else None if self.workers is None else self.workers)
        workers = 1
        tours = np.zeros((self.ants, n), np.int64)
        costs = np.zeros(self.ants)
        best_tour, best_cost = None, math.inf
        hist_ib, hist_best, hist_t = [], [], []
        last_improved = last_restart = 0
        stop_reason = "iterations"
        it = 0
        pool = None
        try:
            for it in range(1, self.stop.iterations + 1):
                choice = tau ** tr.alpha * eta_pow if tr.alpha != 1.0 else tau * eta_pow
                seeds = rng.integers(0, 2**63 - 1, size=self.ants, dtype=np.int64)
                args = (choice, nn, d, tr.q0)
                tail = (tau, eta_pow, tr.alpha, xi, local_tau0, symmetric, self.max_segment,
                        self.local_search)
                threads, t_it = pace.next(), time.perf_counter()
                if threads == 1:
                    _kernels.run_ants(*args, seeds, tours, costs, *tail)
                else:
                    pool = pool or ThreadPoolExecutor(limit)
                    workers = max(workers, threads)
                    futures = [pool.submit(_kernels.run_ants, *args, seeds[c[0]:c[-1] + 1],
                                           tours[c[0]:c[-1] + 1], costs[c[0]:c[-1] + 1],
                                           *tail)
                               for c in np.array_split(np.arange(self.ants), threads)
                               if len(c)]
                    for f in futures:
                        f.result()
                pace.measured(time.perf_counter() - t_it, 1, threads)
                ib = int(np.argmin(costs))
                if costs[ib] < best_cost * (1.0 - 1e-12):
                    best_cost = float(costs[ib])
                    best_tour = tours[ib].copy()
                    last_improved = it
                    if bounds is not None and best_cost > 0.0:
                        tau_max = bounds.tau_max(gu.q, gu.rho, best_cost)
                        tau_min = bounds.tau_min(tau_max, n)
                hist_ib.append(float(costs[ib]))
                hist_best.append(best_cost)
                hist_t.append(time.perf_counter() - t0)
                if best_cost <= 0.0:  # no tour is shorter: weights are non-negative
                    stop_reason = "zero_cost"
                    break
                # evaporation and deposit (eqs. 7-9), then the MAX-MIN bounds
                tau *= gu.rho
                for tour_k, cost_k in self._depositors(it, tours, costs, ib, best_tour,
                                                       best_cost):
                    amount = gu.q / cost_k if gu.model == "ant_cycle" else gu.q
                    _kernels.deposit_tour(tau, tour_k, amount, symmetric)
                if bounds is not None:
                    np.clip(tau, tau_min, tau_max, out=tau)
                    if bounds.reinit_after is not None and \
                            it - max(last_improved, last_restart) >= bounds.reinit_after:
                        tau[:] = tau_max
                        last_restart = it
                if callback is not None and callback(it, best_cost):
                    stop_reason = "callback"
                    break
                stop = self.stop
                if stop.target_cost is not None and best_cost <= stop.target_cost:
                    stop_reason = "target_cost"
                    break
                if stop.patience is not None and it - last_improved >= stop.patience:
                    stop_reason = "patience"
                    break
                if stop.time_limit is not None and time.perf_counter() - t0 >= \
                        stop.time_limit:
                    stop_reason = "time_limit"
                    break
        finally:
            if pool is not None:
                pool.shutdown()
        elapsed = time.perf_counter() - t0
        return Ordering(sequence=best_tour, cost=float(_kernels.tour_cost(d, best_tour)),
                        closed=True, method="colony", elapsed_s=elapsed,
                        stats={"iterations": it, "stop_reason": stop_reason,
                               "symmetric": symmetric, "workers": workers,
                               "nearest_neighbour_cost": nn_cost,
                               "best_iteration": last_improved},
                        history={"iteration_best_cost": np.array(hist_ib),
                                 "best_cost": np.array(hist_best),
                                 "time_s": np.array(hist_t)})

    def _depositors(self, it, tours, costs, ib, best_tour, best_cost):
        who = self.global_update.depositors
        if who == "all":
            return [(tours[k], costs[k]) for k in range(len(costs))]
        if who == "best_so_far" or (self.best_every is not None and it % self.best_every == 0):
            return [(best_tour, best_cost)]
        return [(tours[ib], costs[ib])]


#: the named variants of the ordering colony
TOUR_PRESETS = {
    # MAX-MIN Ant System with local search (Stützle & Hoos 2000)
    "mmas": TourColony(),
    # Ant Colony System (Dorigo & Gambardella 1997): greedy share, local update, best-so-far
    "acs": TourColony(ants=10, transition=Transition(alpha=1.0, beta=2.0, q0=0.9),
                      local_update=LocalUpdate(xi=0.1),
                      global_update=GlobalUpdate(rho=0.9, q=1.0, depositors="best_so_far"),
                      bounds=None, best_every=None),
}
