"""The ant colony engine: one engine, its behaviour chosen by rule objects.

:class:`AntColony` runs the loop of paper sec. 3 -- construct ``m`` tours, update pheromone,
record the iteration -- with each rule (transition, local update, global update, MAX-MIN
bounds, construction, stop, local search) given as a frozen object from
:mod:`antpath.aco_rules`.  The named variants (Ant System, ACS, MMAS, the paper's modified
algorithm) are presets in :mod:`antpath.presets`.

The hot loops (tours, evaporation, deposit, clamping) run in :mod:`antpath._kernels`.  All
randomness comes from one ``numpy.random.Generator`` seeded per run: each iteration draws one
64-bit seed per ant, which fixes that ant's whole random stream, so the same seed gives the
same result bit for bit.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .. import _kernels
from ..cost import CostModel
from ..errors import InvalidParameterError
from ..exact import AStar
from ..grid import VoxelGrid
from ..problem import Problem
from ..result import Result
from .rules import (
    OPTIONAL_RULES,
    RULES,
    Construction,
    GlobalUpdate,
    LocalSearch,
    LocalUpdate,
    MaxMinBounds,
    StopRule,
    Transition,
    flat_params,
)

__all__ = ["AntColony", "resolve_seed"]


def resolve_seed(seed) -> int:
    """The seed a run uses: ``seed`` itself, or fresh entropy (recorded) when ``None``."""
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidParameterError(f"seed must be a whole number >= 0, got {seed!r}")
    return int(seed)


#: flat parameter name -> (rule attribute of AntColony, field of that rule), derived from
#: the rules' own declarations (:func:`antpath.colony.rules.flat_params`)
FLAT_PARAMS = {flat: (attr, fld) for flat, (attr, fld, _) in flat_params().items()}
_RULE_TYPES = RULES
_OPTIONAL_RULES = OPTIONAL_RULES


class AntColony:
    """Ant colony path planner (paper sec. 3), composed of rule objects.

    Parameters
    ----------
    ants : int
        Colony size m (Table 1: 31).
    transition : Transition
        Eqs. 4-5: α, β, q0.
    global_update : GlobalUpdate
        Eqs. 7-9: persistence ρ, Q, deposit model, which ants deposit.
    local_update : LocalUpdate or None
        Eq. 6 (ACS); ``None`` turns it off, as the paper's modified algorithm does.
    bounds : MaxMinBounds or None
        MAX-MIN bounds and start at tau_max (sec. 3.3); ``None`` for unbounded pheromone.
    construction : Construction
        Dead-end policy and step cap.
    stop : StopRule
        Iterations M and the other stop criteria.
    local_search : LocalSearch or None
        Beyond the paper: exact re-optimisation of the iteration-best inside a corridor.
    tau0 : float or None
        Initial pheromone without bounds; ``None`` uses ``Q / W_lb`` (one ant-cycle deposit
        of a path as cheap as the lower bound W_lb from start to goal).
    name : str
        Name recorded in results (the preset's name).

    The constructor only stores its arguments; :meth:`solve` does the work.
    """

    def __init__(self, *, ants: int = 31, transition: Transition | None = None,
                 global_update: GlobalUpdate | None = None,
                 local_update: LocalUpdate | None = None,
                 bounds: MaxMinBounds | None = None,
                 construction: Construction | None = None, stop: StopRule | None = None,
                 local_search: LocalSearch | None = None, tau0: float | None = None,
                 name: str = "aco"):
        self.ants = ants
        self.transition = transition or Transition()
        self.global_update = global_update or GlobalUpdate()
        self.local_update = local_update
        self.bounds = bounds
        self.construction = construction or Construction()
        self.stop = stop or StopRule()
        self.local_search = local_search
        self.tau0 = tau0
        self.name = name
        self._check()

    def _check(self):
        if isinstance(self.ants, bool) or not isinstance(self.ants, int | np.integer) \
                or not 1 <= self.ants <= MAX_ANTS:
            raise InvalidParameterError(
                f"ants must be a whole number in 1..{MAX_ANTS:,}, got {self.ants!r}")
        for attr, typ in _RULE_TYPES.items():
            val = getattr(self, attr)
            if val is not None and not isinstance(val, typ):
                raise InvalidParameterError(f"{attr} must be a {typ.__name__}")
        if self.tau0 is not None:
            if isinstance(self.tau0, bool) or not isinstance(self.tau0, int | float | np.number) \
                    or not (math.isfinite(self.tau0) and self.tau0 > 0):
                raise InvalidParameterError(
                    f"tau0 must be a positive number, got {self.tau0!r}")
            if self.bounds is not None:
                raise InvalidParameterError(
                    "tau0 sets the initial pheromone without bounds; with MAX-MIN bounds "
                    "pheromone starts at tau_max (turn bounds off or drop tau0)")

    # ------------------------------------------------------------ parameters
    def get_params(self) -> dict:
        """Every parameter, flat and JSON-ready; ``with_params(**p)`` rebuilds the colony."""
        out = {"name": self.name, "ants": int(self.ants), "tau0": self.tau0}
        for attr in _RULE_TYPES:
            rule = getattr(self, attr)
            if attr in _OPTIONAL_RULES:
                out[attr] = rule is not None
        for flat, (attr, fld) in FLAT_PARAMS.items():
            rule = getattr(self, attr)
            out[flat] = getattr(rule, fld) if rule is not None else None
        return out

    def with_params(self, **params) -> AntColony:
        """A copy with some parameters changed, by the flat names of :meth:`get_params`.

        Setting a parameter of an optional rule that is off (e.g. ``xi`` while
        ``local_update`` is off) turns that rule on; ``local_update=False`` turns it off.
        """
        kw = {a: getattr(self, a) for a in _RULE_TYPES}
        ants, tau0, name = self.ants, self.tau0, self.name
        switched_off = set()
        for attr in _OPTIONAL_RULES:
            if attr in params:
                on = params.pop(attr)
                if not isinstance(on, bool | np.bool_):
                    raise InvalidParameterError(
                        f"{attr} switches a rule on or off and must be True or False, "
                        f"got {on!r}")
                if not on:
                    kw[attr] = None
                    switched_off.add(attr)
                elif kw[attr] is None:
                    kw[attr] = _RULE_TYPES[attr]()
        changes: dict[str, dict] = {}
        for key, value in params.items():
            if key == "ants":
                ants = value
            elif key == "tau0":
                tau0 = value
            elif key == "name":
                name = value
            elif key in FLAT_PARAMS:
                attr, fld = FLAT_PARAMS[key]
                if value is None and attr in _OPTIONAL_RULES and kw[attr] is None:
                    continue
                if attr in switched_off:
                    raise InvalidParameterError(
                        f"{key} belongs to {attr}, which the same call turns off")
                changes.setdefault(attr, {})[fld] = value
            else:
                raise InvalidParameterError(
                    f"unknown colony parameter {key!r}; known: ants, tau0, "
                    f"{', '.join(FLAT_PARAMS)}, {', '.join(_OPTIONAL_RULES)}")
        for attr, fields_ in changes.items():
            base = kw[attr] if kw[attr] is not None else _RULE_TYPES[attr]()
            kw[attr] = replace(base, **fields_)
        return AntColony(ants=ants, tau0=tau0, name=name, **kw)

    def __repr__(self) -> str:
        return f"AntColony(name={self.name!r}, ants={self.ants})"

    # ------------------------------------------------------------ solving
    def solve(self, problem: Problem, *, seed: int | None = None, callback=None) -> Result:
        """Run the colony on ``problem``.

        Parameters
        ----------
        problem : Problem
            The query (not modified).
        seed : int, optional
            Seed of the run's random stream; fresh entropy (recorded in the result) if None.
        callback : callable, optional
            ``callback(info)`` after each iteration with ``info`` a dict of ``iteration``,
            ``iterations`` and ``best_cost``; a true return value stops the run.

        Returns
        -------
        Result
            ``"solved"`` with the best path found, or ``"not_found"`` when no ant reached the
            goal (which proves nothing about reachability).
        """
        t0 = time.perf_counter()
        if not isinstance(problem, Problem):
            raise InvalidParameterError(
                f"solve() needs a Problem, got {type(problem).__name__}")
        if callback is not None and not callable(callback):
            raise InvalidParameterError(f"callback must be callable, got {callback!r}")
        seed = resolve_seed(seed)
        rng = np.random.default_rng(seed)
        params = self.get_params()
        cs = problem.grid.cell_size
        cost = problem.cost
        px, py, _ = problem.padded_shape
        pxy = px * py
        tr, gu, bounds, stop = self.transition, self.global_update, self.bounds, self.stop
        m = int(self.ants)

        if problem.start == problem.goal:
            path = np.asarray([problem.start], np.int64)
            return Result("solved", self.name, problem, path, 0.0, 0.0, 0.0, seed, params,
                          time.perf_counter() - t0, stats={"iterations": 0,
                                                           "best_iteration": 0,
                                                           "stop_reason": "start_is_goal"})

        w_lb = cost.lower_bound(problem.start, problem.goal, cs)
        if bounds is not None:
            tau_init = bounds.tau_max(gu.q, gu.rho, w_lb)
        else:
            tau_init = self.tau0 if self.tau0 is not None else gu.q / w_lb
        local_xi = self.local_update.xi if self.local_update is not None else 0.0
        local_tau0 = 0.0
        if self.local_update is not None:
            local_tau0 = self.local_update.tau0 if self.local_update.tau0 is not None \
                else tau_init
        n_free = problem.grid.n_cells - problem.grid.n_occupied
        max_steps = self.construction.max_steps
        if max_steps is None:
            octile = CostModel(climb_weight=0).lower_bound(problem.start, problem.goal)
            max_steps = default_max_steps(n_free, octile)
        backtrack = self.construction.dead_end == "backtrack"
        # a tour is a simple path, so its stack never holds more than the free cells
        stack = min(max_steps, n_free) + 1

        n = problem.blocked.shape[0]
        slot = np.full(n, -1, np.int32)  # int32: 4 bytes a cell even on 60 M-cell maps
        rows = np.empty((1024, 26), np.float64)
        nrows = 0
        background = tau_init
        tabu = np.zeros(n, np.int32)
        move_mask = np.zeros(n, np.uint32)  # legal moves per cell, filled as ants arrive
        stamp = 1
        work_cells = np.empty(stack, np.int64)
        work_dirs = np.empty(stack, np.int64)
        store_cells = np.empty(1024, np.int64)
        store_dirs = np.empty(1024, np.int64)
        offsets = np.empty(m + 1, np.int64)
        reached = np.empty(m, np.bool_)
        costs = np.empty(m, np.float64)
        eta_pow, log_weights = visibility_table(problem.grid.shape, cs, tr.alpha, tr.beta)
        dir_of_offset = {int(o): d for d, o in enumerate(problem.move_offsets)}

        best_cost = math.inf
        best_cells = best_dirs = None
        best_iteration = 0
        tau_min, tau_max = 0.0, math.inf
        hist = {k: [] for k in ("best_cost", "iteration_best_cost", "mean_cost", "n_reached",
                                "tau_min", "tau_max")}
        stop_reason = "iterations"
        since_improvement = 0
        since_reinit = 0
        it = 0
        for it in range(1, stop.iterations + 1):
            if (it - 1) % _SEED_BLOCK == 0:  # the same stream as one draw per iteration
                block = rng.integers(0, 2**63 - 1, dtype=np.int64,
                                     size=(min(_SEED_BLOCK, stop.iterations - it + 1), m))
                block = block.astype(np.uint64)
            seeds = block[(it - 1) % _SEED_BLOCK]
            if stamp + m >= 2**31:  # int32 stamps: start afresh long before they wrap
                tabu[:] = 0
                stamp = 1
            rows, nrows, store_cells, store_dirs = _kernels.construct(
                problem.blocked, px, pxy, problem.start_flat, problem.goal_flat,
                problem.move_offsets, problem.check_offsets, problem.check_counts,
                problem.move_costs, slot, rows, nrows, background, tr.alpha, eta_pow,
                log_weights, tr.q0, tabu, stamp, seeds, max_steps, backtrack, local_xi,
                local_tau0, work_cells, work_dirs, store_cells, store_dirs, offsets, reached,
                costs, move_mask)
            stamp += m
            ok = np.flatnonzero(reached)
            it_cost = math.inf
            it_cells = it_dirs = None
            if ok.size:
                k = int(ok[np.argmin(costs[ok])])
                it_cost = float(costs[k])
                it_cells = store_cells[offsets[k]:offsets[k + 1]].copy()
                it_dirs = store_dirs[offsets[k]:offsets[k + 1] - 1].copy()
                if self.local_search is not None:
                    improved = _corridor_search(problem, it_cells, self.local_search.radius)
                    if improved is not None and improved[1] < it_cost:
                        it_cells, it_cost = improved
                        it_dirs = np.asarray([dir_of_offset[int(o)]
                                              for o in np.diff(it_cells)], np.int64)
            if it_cost < best_cost:
                best_cost, best_cells, best_dirs = it_cost, it_cells, it_dirs
                best_iteration = it
                since_improvement = 0
                since_reinit = 0
            else:
                since_improvement += 1
                since_reinit += 1

            # ---- global update: evaporation (eq. 7), deposits (eqs. 8-9), MAX-MIN clamp
            if gu.depositors == "all":  # ants that missed the goal hold empty ranges
                dep = (store_cells, store_dirs, offsets, costs)
            elif gu.depositors == "iteration_best":
                dep = _one_path(it_cells, it_dirs, it_cost)
            else:
                dep = _one_path(best_cells, best_dirs, best_cost)
            bounded = bounds is not None and best_cells is not None
            if bounded:
                tau_max = bounds.tau_max(gu.q, gu.rho, best_cost)
                tau_min = bounds.tau_min(tau_max, len(best_cells) - 1)
            rows, nrows, background = _kernels.global_update(
                slot, rows, nrows, background, gu.rho, *dep, _MODEL_CODES[gu.model], gu.q,
                problem.move_costs, bounded, tau_min, tau_max)
            if bounded:
                if bounds.reinit_after is not None and since_reinit >= bounds.reinit_after:
                    slot[slot >= 0] = -1
                    nrows = 0
                    background = tau_max
                    since_reinit = 0
                hist_min, hist_max = tau_min, tau_max
            else:
                stored = rows[:nrows]
                hist_min = min(background, float(stored.min())) if nrows else background
                hist_max = max(background, float(stored.max())) if nrows else background

            hist["best_cost"].append(best_cost)
            hist["iteration_best_cost"].append(it_cost)
            hist["mean_cost"].append(float(costs[ok].mean()) if ok.size else math.nan)
            hist["n_reached"].append(int(ok.size))
            hist["tau_min"].append(hist_min)
            hist["tau_max"].append(hist_max)

            if callback is not None and callback({"iteration": it,
                                                  "iterations": stop.iterations,
                                                  "best_cost": best_cost}):
                stop_reason = "callback"
                break
            if stop.target_cost is not None and best_cost <= stop.target_cost:
                stop_reason = "target_cost"
                break
            if stop.patience is not None and since_improvement >= stop.patience:
                stop_reason = "patience"
                break
            if stop.time_limit is not None and time.perf_counter() - t0 >= stop.time_limit:
                stop_reason = "time_limit"
                break

        history = {k: np.asarray(v, dtype=float if k != "n_reached" else np.int64)
                   for k, v in hist.items()}
        for k in ("best_cost", "iteration_best_cost"):
            history[k][~np.isfinite(history[k])] = np.nan
        stats = {"iterations": it, "best_iteration": best_iteration,
                 "stop_reason": stop_reason, "max_steps": max_steps,
                 "pheromone_rows": int(nrows)}
        elapsed = time.perf_counter() - t0
        if best_cells is None:
            return Result("not_found", self.name, problem, np.empty((0, 3), np.int64),
                          math.nan, math.nan, math.nan, seed, params, elapsed,
                          history=history, stats=stats)
        path = problem.from_flat(best_cells).reshape(-1, 3)
        parts = cost.path_cost(path, cs)
        return Result("solved", self.name, problem, path, best_cost, parts.length,
                      parts.climb, seed, params, elapsed, history=history, stats=stats)


_SEED_BLOCK = 64  # iterations whose ant seeds are drawn at once
_MODEL_CODES = {"ant_cycle": 0, "ant_quantity": 1, "ant_density": 2}
_NO_PATH = (np.empty(0, np.int64), np.empty(0, np.int64), np.zeros(1, np.int64),
            np.empty(0, np.float64))


def _one_path(cells, dirs, cost):
    """One depositing path in the flat layout of :func:`antpath._kernels.global_update`."""
    if cells is None:
        return _NO_PATH
    return cells, dirs, np.array([0, len(cells)], np.int64), np.array([cost], np.float64)


MAX_ANTS = 1_000_000


def default_max_steps(n_free: int, octile: float) -> int:
    """Default step cap of an ant: ``min(2 * free cells, max(20000, 1000 + 100 * octile))``.

    With backtracking a tour is a depth-first search, which reaches every reachable goal
    within 2 x free cells moves; the cap keeps that completeness on maps of up to 10,000
    free cells and bounds the time an ant can lose in a large map.
    """
    return int(min(2 * n_free, max(20_000, 1000 + 100 * math.ceil(octile))))


def _log_eta(shape, cell_size: float):
    d2max = sum((int(s) - 1) ** 2 for s in shape)
    with np.errstate(divide="ignore"):
        return np.log(cell_size * np.sqrt(np.arange(d2max + 1, dtype=np.float64)))


def _eta_table(logd: np.ndarray, beta: float, log: bool) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # d = 0 (index 0) with beta = 0; overwritten below
        table = -beta * logd if log else np.exp(-beta * logd)
    table[0] = np.inf  # never read: the goal itself is taken, not weighed
    return table


def eta_pow_table(shape, cell_size: float, beta: float, *, log: bool = False) -> np.ndarray:
    """``eta**beta = d**-beta`` (paper eq. 4) for every squared cell distance in the grid.

    With ``log`` the table holds ``-beta * log(d)`` for the kernel's log-space weighing.
    """
    return _eta_table(_log_eta(shape, cell_size), beta, log)


def visibility_table(shape, cell_size: float, alpha: float, beta: float):
    """The eta table the colony's kernel needs, and whether it is in log space.

    Log space is chosen when ``tau**alpha * eta**beta`` could leave float range.
    """
    logd = _log_eta(shape, cell_size)
    span = beta * float(np.abs(logd[1:]).max()) if logd.size > 1 else 0.0
    log = span > 300 or alpha > 20
    return _eta_table(logd, beta, log), log


def _corridor_search(problem: Problem, flat_cells: np.ndarray, radius: int):
    """Exact optimum inside the cells within ``radius`` (Chebyshev) of a path.

    Returns ``(flat_cells, cost)`` of the corridor optimum, or ``None`` if none is found.
    """
    cells = problem.from_flat(flat_cells).reshape(-1, 3)
    shape = np.asarray(problem.grid.shape)
    lo = np.maximum(cells.min(axis=0) - radius, 0)
    hi = np.minimum(cells.max(axis=0) + radius + 1, shape)
    sub = problem.grid.occupancy[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
    corridor = np.zeros(sub.shape, bool)
    rel = cells - lo
    for c in rel:
        a = np.maximum(c - radius, 0)
        b = c + radius + 1
        corridor[a[0]:b[0], a[1]:b[1], a[2]:b[2]] = True
    sub_grid = VoxelGrid(sub | ~corridor, cell_size=problem.grid.cell_size)
    sub_problem = Problem(sub_grid, tuple(rel[0]), tuple(rel[-1]), cost=problem.cost,
                          corner=problem.corner)
    r = AStar().solve(sub_problem)
    if not r.solved:
        return None
    return problem.to_flat(r.path + lo), r.cost
