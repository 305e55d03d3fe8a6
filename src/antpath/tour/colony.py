"""The ordering colony: ants on the waypoint graph, composed of the path colony's rules.

One iteration (Dorigo & Gambardella 1997; Stützle & Hoos 2000):

========================================  ==================================================
step                                      where
========================================  ==================================================
choice ``tau**α eta**β``, eta = 1/cost     :meth:`TourColony.solve` (:class:`Transition`)
each ant builds a tour (eqs. 4-5), ACS     :func:`antpath._kernels.construct_tour`
local update on crossed legs (eq. 6)       (:class:`LocalUpdate`)
local search on every ant's tour (or the  :func:`antpath._kernels.local_search` (2-opt when
iteration-best's, ``improve``)             symmetric, Or-opt, the segment exchange)
evaporation and deposit (eqs. 7-9)         :meth:`TourColony._update` (:class:`GlobalUpdate`)
MAX-MIN bounds and restart                 :meth:`TourColony._keep_best` and ``_update``
                                           (:class:`MaxMinBounds`, the path colony's
                                           compiled bounds)
stop                                       :class:`StopRule` (the path colony's compiled
                                           stop rule, :func:`antpath._kernels.stop_code`)
========================================  ==================================================

Ants run on several threads (the kernels release the GIL); each ant's tour depends on its
seed alone, and the seeds come from the run's seed, so a run is reproducible whatever the
number of threads -- unless it is stopped by ``time_limit``.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .. import _kernels
from ..colony.rules import GlobalUpdate, LocalUpdate, MaxMinBounds, StopRule, Transition
from ..cores import Pace, free_cores, thread_cap, usable_cores
from ..errors import InvalidParameterError
from .heldkarp import cost_matrix, held_karp
from .ordering import Ordering

__all__ = ["MAX_WORKERS", "TourColony", "TOUR_PRESETS", "candidate_lists", "default_workers",
           "symmetric_equivalent", "without_potential"]


def symmetric_equivalent(dist: np.ndarray, *, rel_tol: float = 1e-9) -> np.ndarray | None:
    """The symmetric matrix every closed tour of ``dist`` costs the same on, when there is
    one; else ``None``.

    When ``dist[a, b] - dist[b, a] = p[b] - p[a]`` for some potential ``p`` -- as the climb
    weight makes a leg matrix, W(a->b) - W(b->a) = k (z_b - z_a) (paper eq. 10: the ascent
    is charged, the descent not) -- a closed tour's potential terms cancel, so it costs
    the same on ``(dist + dist.T) / 2``: the asymmetric TSP is a symmetric one (the
    potential transformation of the TSP literature), solved with 2-opt and tours read
    both ways.  Checked to ``rel_tol`` of the largest entry.
    """
    n = dist.shape[0]
    if n < 3 or not np.all(np.isfinite(dist)):
        return None
    half = (dist - dist.T) / 2.0
    p = half[0]
    scale = max(1.0, float(np.abs(dist).max()))
    if np.abs(half - (p[None, :] - p[:, None])).max() > rel_tol * scale:
        return None
    return (dist + dist.T) / 2.0


def without_potential(dist: np.ndarray) -> np.ndarray:
    """``dist[a, b] - (p[b] - p[a])`` for the potential ``p[b]`` = the median over ``a`` of
    ``(dist[a, b] - dist[b, a]) / 2``: every closed tour costs the same on it, and it is as
    near to symmetric as that potential makes it (exactly, when the asymmetry is a
    potential difference; the median keeps a dummy node's row from tilting the rest).
    What the candidate lists of an asymmetric matrix are sorted by: under the climb
    weight the legs *from* a city are cheapest downhill, whatever is near."""
    p = np.median((dist - dist.T) / 2.0, axis=0)
    return dist - (p[None, :] - p[:, None])


def candidate_lists(dist: np.ndarray, size: int, *, by: str = "both") -> np.ndarray:
    """Each node's ``size`` nearest others, nearest first: by ``dist[a, c] + dist[c, a]``
    (``by="both"``), by the leg from it ``dist[a, c]`` (``"from"``) or by the leg to it
    ``dist[c, a]`` (``"to"``)."""
    n = dist.shape[0]
    size = max(1, min(size, n - 1))
    key = {"both": dist + dist.T, "from": dist, "to": dist.T}[by].astype(float)
    np.fill_diagonal(key, np.inf)
    nn = np.argsort(key, axis=1, kind="stable")[:, :size]
    return np.ascontiguousarray(nn, dtype=np.int64)


#: an iteration's ants go to several threads only when one thread takes this long on them
#: (``cores.Pace``): a Python thread pool's round costs more than numba's, so the bar is
#: higher than the path colony's (a setting, not measured)
PARALLEL_MIN_S = 1e-3


#: whose tours the local search improves (:attr:`TourColony.improve`)
IMPROVE = ("every_ant", "iteration_best")

#: the most threads a tour's parallel work uses (its ants, its legs)
MAX_WORKERS = 8


def default_workers() -> int:
    """The threads a tour's parallel work may use: the cores free now
    (:func:`antpath.cores.free_cores`), at most :data:`MAX_WORKERS`."""
    return free_cores(limit=MAX_WORKERS)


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
        Improve tours by local search: 2-opt (symmetric instances), Or-opt and the segment
        exchange.
    max_segment : int
        Longest segment Or-opt moves.
    exchange : bool
        The local search makes segment exchanges too (the pure 3-opt move that reverses
        nothing, so exact on asymmetric instances: :func:`antpath._kernels.local_search`).
    improve : {"every_ant", "iteration_best"}
        Whose tour the local search improves: every ant's (Stützle & Hoos' MMAS + local
        search, Dorigo & Gambardella's ACS-3-opt) or only the iteration's best
        constructed tour.
    symmetrise : bool
        Order a matrix whose asymmetry is a potential difference (a leg matrix under the
        climb weight) as its symmetric equivalent (:func:`symmetric_equivalent`), on which
        every closed tour costs the same; the tour's cost is summed on ``dist``.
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
    exchange: bool = True
    improve: str = "every_ant"
    symmetrise: bool = True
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
        if self.improve not in IMPROVE:
            raise InvalidParameterError(f"tour colony: improve must be one of "
                                        f"{', '.join(IMPROVE)}, got {self.improve!r}")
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
        if d.shape[0] <= 3:
            tour, _ = held_karp(d)
            return Ordering(sequence=tour, cost=float(_kernels.tour_cost(d, tour)),
                            closed=True, method="trivial", elapsed_s=time.perf_counter() - t0)
        symmetric = bool(np.array_equal(d, d.T))
        same = symmetric_equivalent(d) if self.symmetrise and not symmetric else None
        run = self._start(d if same is None else same, seed)
        stop_reason, it = "iterations", 0
        try:
            for it in range(1, self.stop.iterations + 1):
                ib = self._walk(run)
                self._keep_best(run, it, ib)
                run.history["time_s"].append(time.perf_counter() - t0)
                if run.best_cost <= 0.0:  # no tour is shorter: weights are non-negative
                    stop_reason = "zero_cost"
                    break
                self._update(run, it, ib)
                reason = "callback" if callback is not None and callback(it, run.best_cost) \
                    else self.stop.reason(_kernels.stop_code(
                        run.best_cost, it - run.last_improved, *self.stop.compiled()),
                        time.perf_counter() - t0)
                if reason is not None:
                    stop_reason = reason
                    break
        finally:
            if run.pool is not None:
                run.pool.shutdown()
        return Ordering(sequence=run.best_tour,
                        cost=float(_kernels.tour_cost(d, run.best_tour)), closed=True,
                        method="colony", elapsed_s=time.perf_counter() - t0,
                        stats={"iterations": it, "stop_reason": stop_reason,
                               "symmetric": symmetric, "workers": run.workers,
                               "symmetrised": same is not None,
                               "nearest_neighbour_cost": run.nn_cost,
                               "best_iteration": run.last_improved},
                        history={key: np.array(v) for key, v in run.history.items()})

    def _start(self, d: np.ndarray, seed: int | None) -> _OrderRun:
        """A run before its first iteration: the graph and its candidate lists, the
        visibility, the pheromone at its start (tau_max of the nearest-neighbour tour with
        bounds), the ants' rule, their arrays and their thread pace."""
        n = d.shape[0]
        symmetric = bool(np.array_equal(d, d.T))
        if symmetric:
            nn = nn_in = candidate_lists(d, self.candidates)
        else:  # an ant and the moves add legs from a city, Or-opt legs into it too
            reduced = without_potential(d)
            nn = candidate_lists(reduced, self.candidates, by="from")
            nn_in = candidate_lists(reduced, self.candidates, by="to")
        graph = _kernels.Graph(d, nn, nn_in, symmetric)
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
        rule = _kernels.AntRule(q0=tr.q0, alpha=tr.alpha, xi=xi, tau0=local_tau0,
                                local_search=self.local_search and self.improve == "every_ant",
                                max_segment=self.max_segment,
                                exchange=self.exchange)
        # the ants of an iteration on the threads that pay (one with a local update, which
        # makes later ants see earlier ones); ``workers`` fixes the count
        limit = min(MAX_WORKERS if self.workers is None else self.workers, usable_cores(),
                    thread_cap() or MAX_WORKERS, self.ants)
        pace = Pace(PARALLEL_MIN_S, lambda: limit,
                    fixed=1 if xi > 0 else None if self.workers is None else self.workers)
        return _OrderRun(graph=graph, rule=rule, eta_pow=eta_pow, tau=tau, tau_min=tau_min,
                         tau_max=tau_max, nn_cost=nn_cost, rng=np.random.default_rng(seed),
                         pace=pace, limit=limit, tours=np.zeros((self.ants, n), np.int64),
                         costs=np.zeros(self.ants),
                         workspace=(np.empty(n, np.int64), np.zeros(n, np.uint8),
                                    np.empty(n, np.int64)))

    def _walk(self, run: _OrderRun) -> int:
        """One iteration's ants, on the threads that pay now; returns the iteration-best
        ant (the first of equal costs)."""
        alpha = self.transition.alpha
        choice = run.tau ** alpha * run.eta_pow if alpha != 1.0 else run.tau * run.eta_pow
        trails = _kernels.Trails(run.tau, run.eta_pow, choice)
        seeds = run.rng.integers(0, 2**63 - 1, size=self.ants, dtype=np.int64)
        threads, t_it = run.pace.next(), time.perf_counter()
        if threads == 1:
            _kernels.run_ants(run.graph, trails, run.rule, seeds, run.tours, run.costs)
        else:
            run.pool = run.pool or ThreadPoolExecutor(run.limit)
            run.workers = max(run.workers, threads)
            futures = [run.pool.submit(_kernels.run_ants, run.graph, trails, run.rule,
                                       seeds[c[0]:c[-1] + 1], run.tours[c[0]:c[-1] + 1],
                                       run.costs[c[0]:c[-1] + 1])
                       for c in np.array_split(np.arange(self.ants), threads) if len(c)]
            for f in futures:
                f.result()
        ib = int(np.argmin(run.costs))
        if self.local_search and self.improve == "iteration_best":
            g = run.graph
            run.costs[ib] = _kernels.local_search(g.dist, g.nn, g.nn_in, run.tours[ib],
                                                  *run.workspace,
                                                  g.symmetric, self.max_segment,
                                                  self.exchange)
        run.pace.measured(time.perf_counter() - t_it, 1, threads)
        return ib

    def _keep_best(self, run: _OrderRun, it: int, ib: int) -> None:
        """The best tour so far after iteration ``it``, and the MAX-MIN bounds that follow
        it; the history's costs."""
        costs, bounds, gu = run.costs, self.bounds, self.global_update
        if costs[ib] < run.best_cost * (1.0 - 1e-12):
            run.best_cost = float(costs[ib])
            run.best_tour = run.tours[ib].copy()
            run.last_improved = it
            if bounds is not None and run.best_cost > 0.0:
                run.tau_max = bounds.tau_max(gu.q, gu.rho, run.best_cost)
                run.tau_min = bounds.tau_min(run.tau_max, run.tau.shape[0])
        run.history["iteration_best_cost"].append(float(costs[ib]))
        run.history["best_cost"].append(run.best_cost)

    def _update(self, run: _OrderRun, it: int, ib: int) -> None:
        """Evaporation and deposit (eqs. 7-9), then the MAX-MIN bounds and restart."""
        gu, bounds, tau = self.global_update, self.bounds, run.tau
        tau *= gu.rho
        for tour_k, cost_k in self._depositors(it, run.tours, run.costs, ib, run.best_tour,
                                               run.best_cost):
            amount = gu.q / cost_k if gu.model == "ant_cycle" else gu.q
            _kernels.deposit_tour(tau, tour_k, amount, run.graph.symmetric)
        if bounds is not None:
            np.clip(tau, run.tau_min, run.tau_max, out=tau)
            if bounds.reinit_after is not None and \
                    it - max(run.last_improved, run.last_restart) >= bounds.reinit_after:
                tau[:] = run.tau_max
                run.last_restart = it

    def _depositors(self, it, tours, costs, ib, best_tour, best_cost):
        who = self.global_update.depositors
        if who == "all":
            return [(tours[k], costs[k]) for k in range(len(costs))]
        if who == "best_so_far" or (self.best_every is not None and it % self.best_every == 0):
            return [(best_tour, best_cost)]
        return [(tours[ib], costs[ib])]


@dataclass
class _OrderRun:
    """One run of :class:`TourColony` between its iterations."""

    graph: tuple            #: :class:`antpath._kernels.Graph`
    rule: tuple             #: :class:`antpath._kernels.AntRule`
    eta_pow: np.ndarray
    tau: np.ndarray
    tau_min: float
    tau_max: float
    nn_cost: float
    rng: np.random.Generator
    pace: Pace
    limit: int              #: the most threads the ants run on
    tours: np.ndarray
    costs: np.ndarray
    workspace: tuple        #: the iteration-best's local search: positions, bits, buffer
    pool: ThreadPoolExecutor | None = None
    workers: int = 1
    best_tour: np.ndarray | None = None
    best_cost: float = math.inf
    last_improved: int = 0
    last_restart: int = 0
    history: dict = field(default_factory=lambda: {"iteration_best_cost": [],
                                                   "best_cost": [], "time_s": []})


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
