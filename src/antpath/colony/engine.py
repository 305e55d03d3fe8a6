"""The ant colony engine: one engine, its behaviour chosen by rule objects.

:class:`AntColony` runs the loop of paper sec. 3 -- construct ``m`` tours, update pheromone,
record the iteration -- with each rule (transition, local update, global update, MAX-MIN
bounds, construction, stop, local search) given as a frozen object from
:mod:`antpath.colony.rules`.  The named variants (Ant System, ACS, MMAS, the paper's modified
algorithm) are presets in :mod:`antpath.colony.presets`.

A whole run -- every iteration's tours, local search, best-so-far, bounds, global update,
history and stop rules -- runs in one compiled call, :func:`antpath._kernels.run_colony`,
called in pieces of about 20 ms (a budget of ant moves per call) so that a time limit, a
callback or Ctrl-C is heard between them.  The ants of an iteration walk in parallel threads
unless a local update (eq. 6) or "every ant deposits" needs them one after another in ant
order; either way each ant's choices depend only on its seed and the pheromone it sees, so
results are the same for any number of threads.  All randomness comes from one
``numpy.random.Generator`` seeded per run: each iteration draws one 64-bit seed per ant,
which fixes that ant's whole random stream, so the same seed gives the same result bit for
bit.

Where each piece of the paper (sec. 3.2-3.3) is computed:

======================================  ===================================================
paper                                   computed by
======================================  ===================================================
tabu list ``ant(k).visited``            ``_kernels.walk_ant`` (a set of cells per worker,
                                        a slot per cell on small maps, else hashed; an
                                        entry counts under the ant's stamp)
``allowed`` (free, not tabu, legal)     ``_kernels.candidate_weights``
dead end (no allowed cell)              ``_kernels.walk_ant``: backtrack or discard
                                        (``Construction.dead_end``), step cap
                                        :meth:`AntColony._step_cap`, after the first tour
                                        ``Construction.cap_factor`` (``_kernels.run._step_cap``)
m ants per iteration                    ``_kernels.run._walk_in_parallel`` (threads) or
                                        ``_kernels.construct`` (one by one)
iteration-best path                     ``_kernels.run._walk`` (the cheapest ant, first of
                                        equal costs; then the corridor local search
                                        ``_kernels.corridor_search``)
eq. 4  ``p_ij = tau^a eta^b / sum``     weights ``_kernels.candidate_weights``, with
                                        ``eta^b`` from :func:`.visibility.space_visibility`;
                                        the roulette draw ``_kernels.choose``
eq. 5  greedy with probability q0       ``_kernels.choose``
eq. 6  local update (ACS)               ``_kernels.local_update``, after each ant's walk
                                        over the edges it crossed (``TourRule.local_xi``);
                                        its ``tau0`` from :meth:`AntColony._tour_rule`
eq. 7  ``tau <- rho tau + delta``       ``_kernels.global_update`` (``_kernels.evaporate``)
eq. 8  ``delta = sum_k delta^k``        ``_kernels.global_update`` over the depositing
                                        tours (``GlobalUpdate.depositors``), chosen in
                                        ``_kernels.run_colony``
eq. 9  ``delta^k = Q / L(k)``           ``_kernels.deposit`` (model 0, ant-cycle; 1 and 2
                                        are Dorigo's ant-quantity and ant-density)
eq. 10 ``W = L + h k``                  :class:`antpath.cost.CostModel` (the edge costs
                                        ``Problem.move_costs``, summed per tour in
                                        ``_kernels.walk_ant``)
initial ``tau0`` / ``tau_max``          :meth:`AntColony.initial_pheromone`
``tau_max``, ``tau_min`` (MAX-MIN)      ``_kernels.tau_max_of`` / ``tau_min_of``, the one
                                        compiled rule behind ``MaxMinBounds.tau_max`` /
                                        ``tau_min`` and the run's update whenever the best
                                        improves; the clamp in ``_kernels.global_update``
stop rule (target cost, patience)       ``_kernels.stop_code`` in the run (and the tour
                                        colony), the reason ``StopRule.reason``
======================================  ===================================================
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from .. import _kernels
from ..cost import CostModel
from ..errors import InvalidParameterError
from ..problem import Problem
from ..result import Result
from .crew import new_crew
from .guidance import coarse_guide, coarse_route_path
from .rules import (
    OPTIONAL_RULES,
    RULES,
    Construction,
    GlobalUpdate,
    Guidance,
    LocalSearch,
    LocalUpdate,
    MaxMinBounds,
    StopRule,
    Transition,
    flat_params,
)
from .threads import PARALLEL_MIN_S, PRIOR_S_PER_MOVE, borderline, prior_iteration_s, walkers
from .visibility import space_visibility

if TYPE_CHECKING:  # the kernels' named tuples, for annotations; numba loads on first use
    from .._kernels import Crew, Pheromone, RunRule, RunState, TourRule, Tours
    from ..cores import Pace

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
    guidance : Guidance or None
        Beyond the paper: visibility from a coarse cost-to-go field instead of 1 / d.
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
                 local_search: LocalSearch | None = None, guidance: Guidance | None = None,
                 tau0: float | None = None, name: str = "aco"):
        self.ants = ants
        self.transition = transition or Transition()
        self.global_update = global_update or GlobalUpdate()
        self.local_update = local_update
        self.bounds = bounds
        self.construction = construction or Construction()
        self.stop = stop or StopRule()
        self.local_search = local_search
        self.guidance = guidance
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
    def solve(self, problem: Problem, *, seed: int | None = None, callback=None,
              threads: int | None = None) -> Result:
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
        threads : int, optional
            Walk the ants on this many threads (at most numba's threads and one per ant;
            colonies with a local update or where every ant deposits walk them one by
            one).  ``None``: as many as pay -- one unless an iteration is long enough to
            share and other cores are free (see docs/architecture.md, "Threads").  The
            result is the same for any number of threads.

        Returns
        -------
        Result
            ``"solved"`` with the best path found, or ``"not_found"`` when no ant reached the
            goal (which proves nothing about reachability).
        """
        return self.solve_with_pheromone(problem, None, seed=seed, callback=callback,
                                         threads=threads)[0]

    def solve_with_pheromone(self, problem: Problem, pheromone: Pheromone | None, *,
                             seed: int | None = None, callback=None,
                             threads: int | None = None) -> tuple[Result, Pheromone | None]:
        """:meth:`solve` starting from the store ``pheromone`` (a copy is used; ``None``:
        the cold start of :meth:`solve`, the same result bit for bit) instead of
        :meth:`initial_pheromone` everywhere; returns the result and the run's final store
        (``None`` when start is goal).  The run's best tour and MAX-MIN bounds start
        unset, as in a cold start: the bounds follow the first tour found on ``problem``
        and clamp the store from the first update on (docs/fly.md, "The colony that
        remembers")."""
        started = time.perf_counter()
        _check_solve_arguments(problem, callback, threads)
        if pheromone is not None and not isinstance(pheromone, _kernels.Pheromone):
            raise InvalidParameterError("pheromone must be a store a run handed back")
        seed = resolve_seed(seed)
        params = self.get_params()
        if problem.start == problem.goal:
            return Result(status="solved", planner=self.name, problem=problem,
                          path=np.asarray([problem.start], np.int64), cost=0.0, length=0.0,
                          climb=0.0, seed=seed, params=params,
                          elapsed_s=time.perf_counter() - started,
                          stats={"iterations": 0, "best_iteration": 0,
                                 "stop_reason": "start_is_goal"}), None
        run = self._start(problem, threads, pheromone)
        history, stop_reason = self._iterate(run, np.random.default_rng(seed), callback,
                                             started)
        ints, floats = run.state.ints, run.state.floats
        stats = {"iterations": history.shape[0],
                 "best_iteration": int(ints[_kernels.BEST_ITERATION]),
                 "stop_reason": stop_reason or "iterations", "max_steps": run.tour_rule.max_steps,
                 "pheromone_rows": int(run.pheromone.nrows)}
        n_best = int(ints[_kernels.BEST_LENGTH])
        best = (float(floats[_kernels.BEST_COST]), run.state.cells[:n_best].copy()) \
            if n_best else None
        return self._result(problem, best, _history_arrays(history), stats, seed, params,
                            started), run.pheromone

    def may_share_ants(self, problem: Problem) -> bool:
        """Whether a run on ``problem`` may walk its ants on several threads (so that a
        warm-up compiles that kernel too): the colony lets ants walk in shares, numba has
        more than one thread here, and the first guess of an iteration's work is at least
        half :data:`PARALLEL_MIN_S` (below it the run stays on one thread unless an
        iteration turns out much longer than guessed)."""
        guess = prior_iteration_s(problem, self.ants)
        return (self.local_update is None and self.global_update.depositors != "all"
                and (guess >= PARALLEL_MIN_S or borderline(guess))
                and _kernels.worker_count(self.ants) > 1)

    # ------------------------------------------------------------ the run, call by call
    def _start(self, problem: Problem, threads: int | None, warm: Pheromone | None) -> _Run:
        """A run before its first iteration: its rules, the initial pheromone (a copy of
        ``warm`` if given; the ``guided`` start's seeded tour), the ants' scratch space and
        their thread count."""
        initial_pheromone = self.initial_pheromone(problem)
        free_cells = problem.grid.n_cells - problem.grid.n_occupied  # a count over the map
        max_steps = self._step_cap(problem, free_cells)
        rule = self._tour_rule(problem, initial_pheromone, max_steps)
        run_rule = self._run_rule(problem, max_steps)
        pheromone = _kernels.new_pheromone(initial_pheromone) if warm is None else \
            _kernels.Pheromone(warm.index.copy(), warm.row_cells.copy(), warm.rows.copy(),
                               warm.nrows, warm.background)
        # a tour is a simple path, so its stack never holds more than the free cells
        stack = min(max_steps, free_cells) + 1
        crossed = max_steps if self.local_update is not None else 0
        pace = walkers(run_rule.parallel, self.ants, prior_iteration_s(problem, self.ants),
                       threads)
        crew, tours = new_crew(problem, stack, self.ants, 1, crossed)
        state = _kernels.new_run_state()
        if self.guidance is not None:
            pheromone, state = self._seeded(problem, pheromone, state, warm is not None)
        return _Run(problem, rule, run_rule, pace, stack, crossed, pheromone, crew, tours,
                    state)

    def _iterate(self, run: _Run, rng: np.random.Generator, callback,
                 started: float) -> tuple[np.ndarray, str | None]:
        """The run's iterations, in compiled calls of about 20 ms (one iteration each with a
        callback), each iteration's ants seeded from ``rng``.  Returns the history rows of
        the iterations done and why the run stopped (``None``: it ran out of iterations)."""
        iterations = self.stop.iterations
        history = np.empty((min(iterations, _SEED_BLOCK), len(_kernels.HISTORY)))
        one_by_one = callback is not None
        # moves per compiled call (0: no limit): calls of about 20 ms, so that a time limit
        # or Ctrl-C is heard; the first guesses 100 ns a move, or is one iteration under a
        # time limit or when the guess at an iteration's work is too uncertain to choose
        # the threads by (one iteration measures it)
        unsure = run.pace.fixed is None and run.run_rule.parallel and borderline(run.pace.round_s)
        budget = 0 if one_by_one else 1 if self.stop.time_limit is not None or unsure \
            else _FIRST_BUDGET
        done, stop_reason = 0, None
        while stop_reason is None and done < iterations:
            block = rng.integers(0, 2**63 - 1, dtype=np.int64,
                                 size=(min(_SEED_BLOCK, iterations - done), self.ants))
            block = block.astype(np.uint64)
            if history.shape[0] < done + block.shape[0]:
                history = np.concatenate([history, np.empty((max(history.shape[0],
                                                                 block.shape[0]),
                                                             history.shape[1]))])
            first = done
            while stop_reason is None and done - first < block.shape[0]:
                seeds = block[done - first:done - first + 1 if one_by_one else None]
                done, budget = self._call(run, seeds, history, done, budget)
                stop_reason = self._stop_reason(done, run.state, started, callback)
        return history[:done], stop_reason

    def _call(self, run: _Run, seeds: np.ndarray, history: np.ndarray, done: int,
              budget: int) -> tuple[int, int]:
        """One compiled call from iteration ``done`` on, on the threads that pay now, within
        ``budget`` ant moves (0: every row of ``seeds``).  Returns the iterations done and
        the next call's budget; the work it measured goes to the run's pace."""
        threads = run.pace.next()
        if threads > run.crew.best_ant.shape[0]:
            run.crew = new_crew(run.problem, run.stack, self.ants, threads, run.crossed)[0]
        t0, before, moves = time.perf_counter(), done, int(run.state.ints[_kernels.MOVES_MADE])
        with _kernels.on_threads(threads):
            run.pheromone, run.tours, run.state = _kernels.run_colony(
                run.problem.tables, run.pheromone, run.tour_rule, run.run_rule, run.crew, run.tours,
                run.state, seeds, history, done, budget, threads if threads > 1 else None,
                None if run.run_rule.parallel else run.crew.crossed,
                run.run_rule.ls_radius if run.run_rule.ls_radius >= 0 else None,
                run.tour_rule.guide if self.guidance is not None else None)
        elapsed = time.perf_counter() - t0
        done = int(run.state.ints[_kernels.ITERATIONS_DONE])
        made = int(run.state.ints[_kernels.MOVES_MADE]) - moves
        if done > before:  # an iteration's work, counted in ant moves
            run.pace.round_s = made / (done - before) * PRIOR_S_PER_MOVE
        if budget:
            per_move = elapsed / max(made, 1)
            budget = max(1, int(0.02 / max(per_move, 1e-10)))
        return done, budget

    # ------------------------------------------------------------ the steps of solve
    def initial_pheromone(self, problem: Problem) -> float:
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

    def _seeded(self, problem: Problem, pheromone: Pheromone, state: RunState, warm: bool):
        """The ``guided`` start: the best tour so far is the optimum inside the tube around
        the coarse route, and (with bounds) its moves hold tau_max while every other edge
        starts at tau_min -- the state a colony would be in had an ant found it (a
        ``warm`` store is kept instead, clamped to those bounds)."""
        block = self.guidance.block
        seed = coarse_route_path(problem, block, 2 * block)
        if seed is None:
            return pheromone, state
        cells, cost = seed
        n = cells.shape[0]
        ints, floats = state.ints, state.floats
        if self.bounds is not None:
            deposit = self.global_update
            tau_max = self.bounds.tau_max(deposit.q, deposit.rho, cost)
            tau_min = self.bounds.tau_min(tau_max, n - 1)
            base = _kernels.new_pheromone(tau_min) if not warm else pheromone._replace(
                background=min(max(pheromone.background, tau_min), tau_max))
            if warm:
                _kernels.clamp(base.rows, base.nrows, tau_min, tau_max)
            pheromone, dirs = _kernels.seed_pheromone(base, problem.tables, cells, tau_max)
            floats[_kernels.TAU_MIN], floats[_kernels.TAU_MAX] = tau_min, tau_max
            ints[_kernels.BOUNDS_SET] = 1
        else:
            _, dirs = _kernels.seed_pheromone(_kernels.new_pheromone(1.0), problem.tables,
                                              cells, 1.0)
        best_cells, best_dirs = np.empty(2 * n, np.int64), np.empty(2 * n, np.int64)
        best_cells[:n], best_dirs[:n] = cells, dirs[:n]
        ints[_kernels.BEST_LENGTH] = n
        floats[_kernels.BEST_COST] = cost
        return pheromone, state._replace(cells=best_cells, dirs=best_dirs)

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
        eta_pow, log_weights = space_visibility(problem.space, transition.alpha,
                                                transition.beta)
        local_tau0 = 0.0
        if local is not None:
            local_tau0 = local.tau0 if local.tau0 is not None else initial_pheromone
        rule = _kernels.TourRule(alpha=transition.alpha, eta_pow_by_d2=eta_pow,
                        log_weights=log_weights, q0=transition.q0, max_steps=max_steps,
                        backtrack=self.construction.dead_end == "backtrack",
                        local_xi=local.xi if local is not None else 0.0,
                        local_tau0=local_tau0)
        if self.guidance is not None:
            guide, nx, ny = coarse_guide(problem, self.guidance.block)
            # h^-beta stays in float range unless beta * log(h) can pass 300 (h < 1e9 cells)
            log = transition.alpha > 20 or transition.beta * math.log(1e9) > 300
            rule = rule._replace(log_weights=log, beta=float(transition.beta), guide=guide,
                                 guide_b=int(self.guidance.block), guide_nx=nx,
                                 guide_nxy=nx * ny)
        return rule

    def _run_rule(self, problem: Problem, max_steps: int) -> RunRule:
        """What the fused run needs beside the tour rule: updates (eqs. 7-9), bounds, stop
        rule, local search and the step cap once a tour has arrived."""
        deposit, bounds = self.global_update, self.bounds
        factor = self.construction.cap_factor
        target_cost, patience = self.stop.compiled()
        return _kernels.RunRule(
            persistence=deposit.rho, model=_MODEL_CODES[deposit.model], q=deposit.q,
            depositors=_DEPOSITOR_CODES[deposit.depositors], bounded=bounds is not None,
            p_best=bounds.p_best if bounds else 0.5,
            branching=bounds.branching if bounds else 2.0,
            reinit_after=(bounds.reinit_after or 0) if bounds else 0,
            patience=patience, target_cost=target_cost,
            ls_radius=self.local_search.radius if self.local_search is not None else -1,
            cell_size=float(problem.grid.cell_size),
            climb_weight=float(problem.cost.climb_weight),
            climb_abs=problem.cost.climb == "abs",
            shape=np.asarray(problem.grid.shape, np.int64), max_steps=int(max_steps),
            cap_factor=float(factor) if factor is not None else 0.0,
            parallel=self.local_update is None and deposit.depositors != "all")

    def _stop_reason(self, iteration: int, state: RunState, started: float,
                     callback) -> str | None:
        """Why the run stops after ``iteration``, or ``None`` to go on: the callback, then
        the stop rule (:meth:`StopRule.reason`: the compiled run's answer, the time
        limit)."""
        stop = self.stop
        if callback is not None and callback({
                "iteration": iteration, "iterations": stop.iterations,
                "best_cost": float(state.floats[_kernels.BEST_COST])}):
            return "callback"
        return stop.reason(int(state.ints[_kernels.STOP_CODE]), time.perf_counter() - started)

    def _result(self, problem: Problem, best, history: dict, stats: dict, seed: int,
                params: dict, started: float) -> Result:
        """The run's record: the best tour in cells with its cost and parts, or
        ``"not_found"``."""
        elapsed = time.perf_counter() - started
        if best is None:
            return Result(status="not_found", planner=self.name, problem=problem,
                          path=np.empty((0, 3), np.int64), cost=math.nan, length=math.nan,
                          climb=math.nan, seed=seed, params=params, elapsed_s=elapsed,
                          history=history, stats=stats)
        cost, cells = best
        path = problem.from_flat(cells).reshape(-1, 3)
        parts = problem.cost.path_cost(path, problem.grid.cell_size)
        return Result(status="solved", planner=self.name, problem=problem, path=path,
                      cost=cost, length=parts.length, climb=parts.climb, seed=seed,
                      params=params, elapsed_s=elapsed, history=history, stats=stats)


MAX_ANTS = 1_000_000
_SEED_BLOCK = 64  # iterations whose ant seeds are drawn at once
_FIRST_BUDGET = 200_000  # moves in the first compiled call of a run (about 20 ms)
_MODEL_CODES = {"ant_cycle": 0, "ant_quantity": 1, "ant_density": 2}
_DEPOSITOR_CODES = {"all": 0, "iteration_best": 1, "best_so_far": 2}


def default_max_steps(n_free: int, octile: float) -> int:
    """Default step cap of an ant: ``min(2 * free cells, max(20000, 1000 + 100 * octile))``.

    With backtracking a tour is a depth-first search, which reaches every reachable goal
    within 2 x free cells moves; the cap keeps that completeness on maps of up to 10,000
    free cells and bounds the time an ant can lose in a large map.
    """
    return int(min(2 * n_free, max(20_000, 1000 + 100 * math.ceil(octile))))


def _history_arrays(rows: np.ndarray) -> dict[str, np.ndarray]:
    """The Result's per-iteration arrays from the fused run's history rows."""
    arrays = {key: rows[:, i].copy() for i, key in enumerate(_kernels.HISTORY)}
    arrays["n_reached"] = arrays["n_reached"].astype(np.int64)
    for key in ("best_cost", "iteration_best_cost"):
        arrays[key][~np.isfinite(arrays[key])] = np.nan
    return arrays


def _check_solve_arguments(problem, callback, threads) -> None:
    if not isinstance(problem, Problem):
        raise InvalidParameterError(f"solve() needs a Problem, got {type(problem).__name__}")
    if callback is not None and not callable(callback):
        raise InvalidParameterError(f"callback must be callable, got {callback!r}")
    if threads is not None and (isinstance(threads, bool) or not isinstance(
            threads, int | np.integer) or threads < 1):
        raise InvalidParameterError(f"threads must be a whole number >= 1, got {threads!r}")


@dataclass
class _Run:
    """One run between its compiled calls: what every call takes (the problem, the tour
    and run rules, the thread pace; the crew's stack and local-update room, to grow it for
    more threads) and the state the calls hand on (pheromone, crew, tours, run state)."""

    problem: Problem
    tour_rule: TourRule
    run_rule: RunRule
    pace: Pace
    stack: int
    crossed: int
    pheromone: Pheromone
    crew: Crew
    tours: Tours
    state: RunState
