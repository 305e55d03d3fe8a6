"""The ant colony engine: one engine, its behaviour chosen by rule objects.

:class:`AntColony` runs the loop of paper sec. 3 -- construct ``m`` tours, update pheromone,
record the iteration -- with each rule (transition, local update, global update, MAX-MIN
bounds, construction, stop, local search) given as a frozen object from
:mod:`antpath.colony.rules`.  The named variants (Ant System, ACS, MMAS, the paper's modified
algorithm) are presets in :mod:`antpath.colony.presets`.

The hot loops (tours, evaporation, deposit, clamping) run in :mod:`antpath._kernels`.  All
randomness comes from one ``numpy.random.Generator`` seeded per run: each iteration draws one
64-bit seed per ant, which fixes that ant's whole random stream, so the same seed gives the
same result bit for bit.

Where each piece of the paper (sec. 3.2-3.3) is computed:

======================================  ===================================================
paper                                   computed by
======================================  ===================================================
tabu list ``ant(k).visited``            ``_kernels.walk_ant`` (a cell is tabu when it holds
                                        the ant's stamp; stamps from :func:`_first_stamp`)
``allowed`` (free, not tabu, legal)     ``_kernels.candidate_weights``
dead end (no allowed cell)              ``_kernels.walk_ant``: backtrack or discard
                                        (``Construction.dead_end``), step cap
                                        :meth:`AntColony._step_cap`
m ants per iteration                    ``_kernels.construct``
iteration-best path                     ``_kernels.construct`` (the cheapest ant) and
                                        :meth:`AntColony._iteration_best` (local search)
eq. 4  ``p_ij = tau^a eta^b / sum``     weights ``_kernels.candidate_weights``, with
                                        ``eta^b`` from :func:`.visibility.visibility_table`;
                                        the roulette draw ``_kernels.choose``
eq. 5  greedy with probability q0       ``_kernels.choose``
eq. 6  local update (ACS)               ``_kernels.walk_ant`` (``TourRule.local_xi``);
                                        its ``tau0`` from :meth:`AntColony._tour_rule`
eq. 7  ``tau <- rho tau + delta``       ``_kernels.global_update`` (``_kernels.evaporate``)
eq. 8  ``delta = sum_k delta^k``        ``_kernels.global_update`` over the depositing
                                        tours of :meth:`AntColony._depositors`
eq. 9  ``delta^k = Q / L(k)``           ``_kernels.deposit`` (model 0, ant-cycle; 1 and 2
                                        are Dorigo's ant-quantity and ant-density)
eq. 10 ``W = L + h k``                  :class:`antpath.cost.CostModel` (the edge costs
                                        ``Problem.move_costs``, summed per tour in
                                        ``_kernels.walk_ant``)
initial ``tau0`` / ``tau_max``          :meth:`AntColony._initial_pheromone`
``tau_max``, ``tau_min`` (MAX-MIN)      ``MaxMinBounds.tau_max`` / ``tau_min`` via
                                        :meth:`AntColony._pheromone_bounds`; the clamp in
                                        ``_kernels.global_update`` (``_kernels.clamp``)
======================================  ===================================================
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .. import _kernels
from .._kernels import Pheromone, TourRule, Tours, Workspace
from ..cost import CostModel
from ..errors import InvalidParameterError
from ..problem import Problem
from ..result import Result
from .local_search import corridor_search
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
from .visibility import visibility_table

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
        started = time.perf_counter()
        _check_solve_arguments(problem, callback)
        seed = resolve_seed(seed)
        params = self.get_params()
        if problem.start == problem.goal:
            return Result("solved", self.name, problem, np.asarray([problem.start], np.int64),
                          0.0, 0.0, 0.0, seed, params, time.perf_counter() - started,
                          stats={"iterations": 0, "best_iteration": 0,
                                 "stop_reason": "start_is_goal"})

        initial_pheromone = self._initial_pheromone(problem)
        free_cells = problem.grid.n_cells - problem.grid.n_occupied  # a count over the map
        max_steps = self._step_cap(problem, free_cells)
        rule = self._tour_rule(problem, initial_pheromone, max_steps)
        pheromone = _new_pheromone(problem, initial_pheromone)
        # a tour is a simple path, so its stack never holds more than the free cells
        workspace, tours = _new_workspace(problem, min(max_steps, free_cells) + 1, self.ants)
        progress = _Progress()
        history = _History()
        bounds = None  # MAX-MIN (tau_min, tau_max): they follow the best tour
        stamp = 1
        stop_reason = "iterations"
        iteration = 0
        all_seeds = _ant_seeds(np.random.default_rng(seed), self.stop.iterations, self.ants)
        for iteration, seeds in enumerate(all_seeds, start=1):
            stamp = _first_stamp(workspace, stamp, self.ants)
            pheromone, tours, cheapest = _kernels.construct(problem.tables, pheromone, rule,
                                                            workspace, tours, stamp, seeds)
            stamp += self.ants
            iteration_best = self._iteration_best(problem, tours, cheapest)
            if progress.update(iteration_best, iteration):
                bounds = self._pheromone_bounds(progress.best)
            pheromone = self._global_update(problem, pheromone, tours, iteration_best,
                                            progress, bounds)
            history.record(progress.best.cost, iteration_best.cost, tours, pheromone, bounds)
            reason = self._stop_reason(iteration, progress, started, callback)
            if reason is not None:
                stop_reason = reason
                break

        stats = {"iterations": iteration, "best_iteration": progress.best_iteration,
                 "stop_reason": stop_reason, "max_steps": max_steps,
                 "pheromone_rows": int(pheromone.nrows)}
        return self._result(problem, progress.best, history.as_arrays(), stats, seed, params,
                            started)

    # ------------------------------------------------------------ the steps of solve
    def _initial_pheromone(self, problem: Problem) -> float:
        """Pheromone on every edge before the first iteration (sec. 3.3).

        With MAX-MIN bounds ``tau_max`` of the lower bound ``W_lb`` from start to goal;
        without, ``tau0`` or ``Q / W_lb`` (one ant-cycle deposit of a path that cheap).
        """
        deposit = self.global_update
        lower_bound = problem.cost.lower_bound(problem.start, problem.goal,
                                               problem.grid.cell_size)
        if self.bounds is not None:
            return float(self.bounds.tau_max(deposit.q, deposit.rho, lower_bound))
        return float(self.tau0 if self.tau0 is not None else deposit.q / lower_bound)

    def _step_cap(self, problem: Problem, free_cells: int) -> int:
        """The most moves an ant makes: ``Construction.max_steps`` or
        :func:`default_max_steps`."""
        if self.construction.max_steps is not None:
            return self.construction.max_steps
        straight = CostModel(climb_weight=0).lower_bound(problem.start, problem.goal)
        return default_max_steps(free_cells, straight)

    def _tour_rule(self, problem: Problem, initial_pheromone: float,
                   max_steps: int) -> TourRule:
        """How an ant builds its tour: transition (eqs. 4-5), local update (eq. 6), dead
        ends and step cap, as the kernels take them."""
        transition, local = self.transition, self.local_update
        eta_pow, log_weights = visibility_table(problem.grid.shape, problem.grid.cell_size,
                                                transition.alpha, transition.beta)
        local_tau0 = 0.0
        if local is not None:
            local_tau0 = local.tau0 if local.tau0 is not None else initial_pheromone
        return TourRule(alpha=transition.alpha, eta_pow_by_d2=eta_pow,
                        log_weights=log_weights, q0=transition.q0, max_steps=max_steps,
                        backtrack=self.construction.dead_end == "backtrack",
                        local_xi=local.xi if local is not None else 0.0,
                        local_tau0=local_tau0)

    def _iteration_best(self, problem: Problem, tours: Tours, cheapest: int) -> _Tour:
        """The tour of ant ``cheapest`` (the cheapest to reach the goal; -1: none did),
        improved by the local search when it is on.

        The tour may be a view into ``tours``, valid until the next construction.
        """
        if cheapest < 0:
            return _Tour()
        first, end = tours.offsets[cheapest], tours.offsets[cheapest + 1]
        best = _Tour(float(tours.costs[cheapest]), tours.cells[first:end],
                     tours.dirs[first:end - 1])
        if self.local_search is not None:
            improved = corridor_search(problem, best.cells, self.local_search.radius)
            if improved is not None and improved[1] < best.cost:
                cells, cost = improved
                best = _Tour(cost, cells, _moves_along(problem, cells))
        return best

    def _pheromone_bounds(self, best: _Tour) -> tuple[float, float] | None:
        """``(tau_min, tau_max)`` of the MAX-MIN bounds for the best-so-far tour; ``None``
        when unbounded."""
        if self.bounds is None:
            return None
        tau_max = self.bounds.tau_max(self.global_update.q, self.global_update.rho, best.cost)
        return self.bounds.tau_min(tau_max, len(best.cells) - 1), tau_max

    def _depositors(self, tours: Tours, iteration_best: _Tour, best: _Tour) -> Tours:
        """The tours that deposit (eq. 8): every ant's, the iteration best or the best so
        far (``GlobalUpdate.depositors``)."""
        who = self.global_update.depositors
        if who == "all":  # ants that missed the goal hold empty ranges
            return tours
        return _as_tours(iteration_best if who == "iteration_best" else best)

    def _global_update(self, problem: Problem, pheromone: Pheromone, tours: Tours,
                       iteration_best: _Tour, progress: _Progress,
                       bounds: tuple[float, float] | None) -> Pheromone:
        """Evaporation (eq. 7), deposits (eqs. 8-9), the MAX-MIN clamp to ``bounds``
        (``None``: unbounded, or no tour yet) and reset."""
        deposit = self.global_update
        tau_min, tau_max = bounds if bounds is not None else (0.0, math.inf)
        pheromone = _kernels.global_update(
            pheromone, self._depositors(tours, iteration_best, progress.best),
            problem.move_costs, deposit.rho, _MODEL_CODES[deposit.model], deposit.q,
            bounds is not None, tau_min, tau_max)
        if bounds is not None and self.bounds.reinit_after is not None \
                and progress.since_reinit >= self.bounds.reinit_after:
            pheromone = _reset_pheromone(pheromone, tau_max)
            progress.since_reinit = 0
        return pheromone

    def _stop_reason(self, iteration: int, progress: _Progress, started: float,
                     callback) -> str | None:
        """Why the run stops after ``iteration``, or ``None`` to go on (the stop rule and
        the callback; running out of iterations ends the loop itself)."""
        stop, best_cost = self.stop, progress.best.cost
        if callback is not None and callback({"iteration": iteration,
                                              "iterations": stop.iterations,
                                              "best_cost": best_cost}):
            return "callback"
        if stop.target_cost is not None and best_cost <= stop.target_cost:
            return "target_cost"
        if stop.patience is not None and progress.since_improvement >= stop.patience:
            return "patience"
        if stop.time_limit is not None and time.perf_counter() - started >= stop.time_limit:
            return "time_limit"
        return None

    def _result(self, problem: Problem, best: _Tour, history: dict, stats: dict, seed: int,
                params: dict, started: float) -> Result:
        """The run's record: the best tour in cells with its cost and parts, or
        ``"not_found"``."""
        elapsed = time.perf_counter() - started
        if best.cells is None:
            return Result("not_found", self.name, problem, np.empty((0, 3), np.int64),
                          math.nan, math.nan, math.nan, seed, params, elapsed,
                          history=history, stats=stats)
        path = problem.from_flat(best.cells).reshape(-1, 3)
        parts = problem.cost.path_cost(path, problem.grid.cell_size)
        return Result("solved", self.name, problem, path, best.cost, parts.length,
                      parts.climb, seed, params, elapsed, history=history, stats=stats)


MAX_ANTS = 1_000_000
_SEED_BLOCK = 64  # iterations whose ant seeds are drawn at once
_MODEL_CODES = {"ant_cycle": 0, "ant_quantity": 1, "ant_density": 2}
_HISTORY_KEYS = ("best_cost", "iteration_best_cost", "mean_cost", "n_reached", "tau_min",
                 "tau_max")


def default_max_steps(n_free: int, octile: float) -> int:
    """Default step cap of an ant: ``min(2 * free cells, max(20000, 1000 + 100 * octile))``.

    With backtracking a tour is a depth-first search, which reaches every reachable goal
    within 2 x free cells moves; the cap keeps that completeness on maps of up to 10,000
    free cells and bounds the time an ant can lose in a large map.
    """
    return int(min(2 * n_free, max(20_000, 1000 + 100 * math.ceil(octile))))


@dataclass
class _Tour:
    """A tour as flat cells and moves with its cost W; no tour when ``cells`` is None."""

    cost: float = math.inf
    cells: np.ndarray | None = None
    dirs: np.ndarray | None = None


@dataclass
class _Progress:
    """The best tour so far and the counters the stop rule and the MAX-MIN reset read."""

    best: _Tour = field(default_factory=_Tour)
    best_iteration: int = 0
    since_improvement: int = 0
    since_reinit: int = 0

    def update(self, iteration_best: _Tour, iteration: int) -> bool:
        """Count the iteration; whether its best tour is the new best so far."""
        if iteration_best.cost < self.best.cost:
            # a copy: the iteration's tour may be a view into the reused tour store
            self.best = _Tour(iteration_best.cost, iteration_best.cells.copy(),
                              iteration_best.dirs.copy())
            self.best_iteration = iteration
            self.since_improvement = self.since_reinit = 0
            return True
        self.since_improvement += 1
        self.since_reinit += 1
        return False


class _History:
    """Per-iteration records (one row of :data:`_HISTORY_KEYS` each), turned into the
    Result's arrays at the end."""

    def __init__(self):
        self.rows: list[tuple] = []

    def record(self, best_cost: float, iteration_best_cost: float, tours: Tours,
               pheromone: Pheromone, bounds: tuple[float, float] | None) -> None:
        if bounds is not None:
            tau_min, tau_max = bounds
        else:  # the extremes of the store, the background included
            tau_min = tau_max = pheromone.background
            if pheromone.nrows:
                stored = pheromone.rows[:pheromone.nrows]
                tau_min = min(tau_min, float(stored.min()))
                tau_max = max(tau_max, float(stored.max()))
        finished_costs = tours.costs[tours.reached]
        n_finished = finished_costs.size
        # sum / count is numpy's own mean, without its overhead
        mean_cost = float(finished_costs.sum()) / n_finished if n_finished else math.nan
        self.rows.append((best_cost, iteration_best_cost, mean_cost, n_finished, tau_min,
                          tau_max))

    def as_arrays(self) -> dict[str, np.ndarray]:
        columns = list(zip(*self.rows, strict=True)) or [()] * len(_HISTORY_KEYS)
        arrays = {key: np.asarray(values, dtype=np.int64 if key == "n_reached" else float)
                  for key, values in zip(_HISTORY_KEYS, columns, strict=True)}
        for key in ("best_cost", "iteration_best_cost"):
            arrays[key][~np.isfinite(arrays[key])] = np.nan
        return arrays


def _check_solve_arguments(problem, callback) -> None:
    if not isinstance(problem, Problem):
        raise InvalidParameterError(f"solve() needs a Problem, got {type(problem).__name__}")
    if callback is not None and not callable(callback):
        raise InvalidParameterError(f"callback must be callable, got {callback!r}")


def _new_pheromone(problem: Problem, background: float) -> Pheromone:
    """An empty pheromone store: every edge holds ``background``, no cell has a row yet."""
    return Pheromone(slot=np.full(problem.blocked.shape[0], -1, np.int32),  # 4 B a cell
                     rows=np.empty((1024, 26), np.float64), nrows=0, background=background)


def _reset_pheromone(pheromone: Pheromone, background: float) -> Pheromone:
    """Every edge back to ``background`` (MAX-MIN reinitialisation); rows are dropped."""
    pheromone.slot[pheromone.slot >= 0] = -1
    return Pheromone(pheromone.slot, pheromone.rows, 0, background)


def _new_workspace(problem: Problem, stack: int, ants: int) -> tuple[Workspace, Tours]:
    """The ants' scratch arrays (a tour stack of ``stack`` cells) and the store of an
    iteration's tours."""
    n_cells = problem.blocked.shape[0]
    workspace = Workspace(tabu=np.zeros(n_cells, np.int32),
                          move_mask=np.zeros(n_cells, np.uint32),  # filled as ants arrive
                          cells=np.empty(stack, np.int64), dirs=np.empty(stack, np.int64))
    tours = Tours(cells=np.empty(1024, np.int64), dirs=np.empty(1024, np.int64),
                  offsets=np.empty(ants + 1, np.int64), reached=np.empty(ants, np.bool_),
                  costs=np.empty(ants, np.float64))
    return workspace, tours


def _ant_seeds(rng: np.random.Generator, iterations: int, ants: int):
    """Each iteration's 64-bit ant seeds, drawn ``_SEED_BLOCK`` iterations at a time (the
    same stream as one draw per iteration)."""
    for first in range(0, iterations, _SEED_BLOCK):
        block = rng.integers(0, 2**63 - 1, dtype=np.int64,
                             size=(min(_SEED_BLOCK, iterations - first), ants))
        yield from block.astype(np.uint64)


def _first_stamp(workspace: Workspace, stamp: int, ants: int) -> int:
    """The tabu stamp of an iteration's first ant (ant ``k`` gets ``stamp + k``)."""
    if stamp + ants >= 2**31:  # int32 stamps: start afresh long before they wrap
        workspace.tabu[:] = 0
        return 1
    return stamp


_REACHED = np.ones(1, np.bool_)  # read by no kernel of the global update
_NO_TOURS = Tours(np.empty(0, np.int64), np.empty(0, np.int64), np.zeros(1, np.int64),
                  np.empty(0, np.bool_), np.empty(0, np.float64))


def _as_tours(tour: _Tour) -> Tours:
    """One tour (or none) in the layout of :func:`antpath._kernels.global_update`."""
    if tour.cells is None:
        return _NO_TOURS
    return Tours(tour.cells, tour.dirs, np.array([0, len(tour.cells)], np.int64), _REACHED,
                 np.array([tour.cost], np.float64))


def _moves_along(problem: Problem, cells: np.ndarray) -> np.ndarray:
    """The move numbers ``d`` of a path of flat cells."""
    move_of_offset = {int(o): d for d, o in enumerate(problem.move_offsets)}
    return np.asarray([move_of_offset[int(o)] for o in np.diff(cells)], np.int64)
