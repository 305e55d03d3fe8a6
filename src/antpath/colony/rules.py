"""The rules an ant colony is composed of: small frozen option objects.

A colony variant is a choice of one object per rule, not a subclass.  Each object validates
its own fields and documents the paper's formula it stands for.  Pheromone follows the paper's
convention (eq. 7): ``tau <- rho * tau + delta_tau`` where ``rho`` is the *persistence*
(the fraction that survives one iteration), not the evaporation rate.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from .. import _kernels
from ..errors import InvalidParameterError

__all__ = [
    "Transition",
    "LocalUpdate",
    "GlobalUpdate",
    "MaxMinBounds",
    "Construction",
    "StopRule",
    "LocalSearch",
    "Guidance",
    "Param",
    "RULES",
    "OPTIONAL_RULES",
    "COLONY_PARAMS",
    "flat_params",
    "DEPOSIT_MODELS",
    "DEPOSITORS",
    "DEAD_END_POLICIES",
]

DEPOSIT_MODELS = ("ant_cycle", "ant_quantity", "ant_density")
DEPOSITORS = ("all", "iteration_best", "best_so_far")
DEAD_END_POLICIES = ("backtrack", "discard")


def _num(owner, name, value, *, lo=None, hi=None, lo_open=False, hi_open=False,
         allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool | np.bool_):
        raise InvalidParameterError(f"{owner}: {name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{owner}: {name} must be a number, got {value!r}") \
            from None
    if not math.isfinite(v):
        raise InvalidParameterError(f"{owner}: {name} must be finite, got {value!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise InvalidParameterError(
            f"{owner}: {name} must be {'>' if lo_open else '>='} {lo:g}, got {value!r}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise InvalidParameterError(
            f"{owner}: {name} must be {'<' if hi_open else '<='} {hi:g}, got {value!r}")
    return v


#: Upper limit of every count (iterations, steps, patience...): far beyond any real run,
#: low enough that buffers sized by it cannot overflow.
MAX_COUNT = 2**31 - 1


def _int(owner, name, value, *, lo=1, allow_none=False):
    if value is None and allow_none:
        return None
    ok = not isinstance(value, bool | np.bool_) and isinstance(value, int | float | np.number)
    if ok and isinstance(value, float | np.floating):
        ok = math.isfinite(value) and float(value).is_integer()
    if not ok:
        raise InvalidParameterError(f"{owner}: {name} must be a whole number, got {value!r}")
    v = int(value)
    if not lo <= v <= MAX_COUNT:
        raise InvalidParameterError(
            f"{owner}: {name} must be in {lo}..{MAX_COUNT:,}, got {value!r}")
    return v


def _choice(owner, name, value, options):
    if value not in options:
        raise InvalidParameterError(
            f"{owner}: {name} must be one of {', '.join(options)}, got {value!r}")
    return value


@dataclass(frozen=True)
class Param:
    """The declaration of one colony parameter: its flat name, CLI flag, range and help.

    Each rule field carries one (``dataclasses.field(metadata={"param": ...})``); the rule
    checks its values by it, :class:`~antpath.colony.engine.AntColony` derives its flat
    parameter names (``get_params`` / ``with_params``) from it, and ``antpath plan`` its
    flags -- so a parameter is declared in one place.
    """

    help: str
    kind: str = "float"            #: "float", "int" or "choice"
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    optional: bool = False         #: ``None`` allowed (the criterion or option is off)
    choices: tuple[str, ...] = ()
    flat: str | None = None        #: flat name, when not the field's own name
    flag: str | None = None        #: CLI flag, when not ``--`` + the flat name
    label: str | None = None       #: how error messages name it, when not the field name

    def check(self, owner: str, name: str, value):
        label = self.label or name
        if self.kind == "choice":
            return _choice(owner, label, value, self.choices)
        if self.kind == "int":
            return _int(owner, label, value, lo=1 if self.lo is None else int(self.lo),
                        allow_none=self.optional)
        return _num(owner, label, value, lo=self.lo, hi=self.hi, lo_open=self.lo_open,
                    hi_open=self.hi_open, allow_none=self.optional)


def _param(default, help: str, **declaration):
    return field(default=default, metadata={"param": Param(help=help, **declaration)})


class _Rule:
    #: how error messages name the rule
    owner = "rule"

    def __post_init__(self):
        for f in fields(self):  # type: ignore[arg-type]
            value = f.metadata["param"].check(self.owner, f.name, getattr(self, f.name))
            object.__setattr__(self, f.name, value)

    def to_dict(self) -> dict:
        return asdict(self)  # type: ignore[call-overload]

    @classmethod
    def params(cls) -> dict[str, Param]:
        """Field name -> its :class:`Param` declaration, in field order."""
        return {f.name: f.metadata["param"] for f in fields(cls)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class Transition(_Rule):
    """How an ant picks its next cell (paper eqs. 4-5).

    Parameters
    ----------
    alpha : float
        Weight α of pheromone in ``tau_ij**α * eta_j**β`` (eq. 4).
    beta : float
        Weight β of visibility ``eta_j = 1 / d(j, goal)`` (eq. 4).
    q0 : float in [0, 1]
        Probability of the greedy choice argmax ``tau**α eta**β`` (pseudo-random
        proportional rule, eq. 5); otherwise the roulette of eq. 4.  ``0`` is pure eq. 4,
        ``1`` purely greedy.
    """

    owner = "transition"
    alpha: float = _param(1.0, "pheromone weight alpha (eq. 4)", lo=0)
    beta: float = _param(5.0, "visibility weight beta (eq. 4)", lo=0)
    q0: float = _param(0.0, "probability of the greedy choice q0 in [0, 1] (eq. 5)",
                       lo=0, hi=1)


@dataclass(frozen=True)
class LocalUpdate(_Rule):
    """ACS local update on each crossed edge: ``tau <- (1 - ξ) tau + ξ tau0`` (paper eq. 6).

    Parameters
    ----------
    xi : float in (0, 1)
        Local evaporation coefficient ξ.
    tau0 : float or None
        The value pulled towards; ``None`` uses the colony's initial pheromone.
    """

    owner = "local update"
    xi: float = _param(0.1, "local update coefficient xi (eq. 6); turns it on",
                       lo=0, hi=1, lo_open=True, hi_open=True)
    tau0: float | None = _param(
        None, "the value eq. 6 pulls crossed edges towards; turns the local update on",
        lo=0, lo_open=True, optional=True, flat="local_tau0")


@dataclass(frozen=True)
class GlobalUpdate(_Rule):
    """Evaporation and deposit after each iteration (paper eqs. 7-9).

    ``tau_ij <- rho * tau_ij + sum_k delta_tau_ij^k`` over the depositing ants ``k``, with
    (Dorigo's three models) ant-cycle ``delta = Q / W_k`` (eq. 9, W_k the ant's cost W = L + k·h,
    eq. 10), ant-quantity ``delta = Q / w_ij`` (w_ij the cost of the edge) or ant-density
    ``delta = Q``, on every edge of ant k's path.

    Parameters
    ----------
    rho : float in (0, 1)
        Pheromone persistence ρ of eq. 7 (the share kept; 1 - ρ evaporates).
    q : float > 0
        Deposit constant Q.
    model : {"ant_cycle", "ant_quantity", "ant_density"}
    depositors : {"all", "iteration_best", "best_so_far"}
        Which ants deposit: every ant that reached the goal (Ant System), the iteration-best
        (the paper's modification, sec. 3.3), or the best-so-far path.
    """

    owner = "global update"
    rho: float = _param(0.3, "pheromone persistence rho in (0, 1) (eq. 7)", lo=0, hi=1,
                        lo_open=True, hi_open=True, label="rho (persistence)")
    q: float = _param(100.0, "deposit constant Q (eq. 9)", lo=0, lo_open=True)
    model: str = _param("ant_cycle", "deposit model (Dorigo)", kind="choice",
                        choices=DEPOSIT_MODELS, flat="deposit")
    depositors: str = _param("iteration_best", "which ants deposit", kind="choice",
                             choices=DEPOSITORS)


@dataclass(frozen=True)
class MaxMinBounds(_Rule):
    """MAX-MIN Ant System bounds (Stützle & Hoos 2000; paper sec. 3.3).

    With persistence ρ (eq. 7) an edge reinforced every iteration by ``Q / W_best`` tends to
    ``tau_max = Q / ((1 - ρ) W_best)``, the upper bound, recomputed whenever the best-so-far
    cost W_best improves.  The lower bound follows Stützle & Hoos from ``p_best``, the
    probability that an ant rebuilds the best path once the colony has converged:
    ``tau_min = tau_max (1 - p_best**(1/n)) / ((avg - 1) p_best**(1/n))`` with ``n`` the number
    of moves of the best path and ``avg`` the mean number of choices at a decision
    (``branching``).  Pheromone starts at the upper bound.

    ``p_best = 0.05`` is Stützle & Hoos' default.  ``branching = 5`` is calibrated, not
    derived: on the ``lab`` scene over 100 seeds the ``paper`` preset reached the exact optimum
    in 95 % / 93 % of runs (cases 1 / 2) with ``branching = 13`` (half of 26 moves) and in
    99 % / 98 % with ``branching = 5`` (``benchmarks/branching.py``); a smaller ``branching``
    raises tau_min and so keeps more exploration alive.  With ``reinit_after`` set, all
    pheromone is reset to tau_max after that many iterations without improvement.
    """

    owner = "bounds"
    p_best: float = _param(0.05, "MAX-MIN p_best for tau_min", lo=0, hi=1, lo_open=True,
                           hi_open=True)
    branching: float = _param(
        5.0, "MAX-MIN mean number of choices per move, for tau_min (default 5)", lo=1,
        lo_open=True)
    reinit_after: int | None = _param(
        None, "reset pheromone after N iterations without improvement (MAX-MIN)",
        kind="int", optional=True)

    def tau_max(self, q: float, rho: float, best_cost: float) -> float:
        """``Q / ((1 - ρ) W_best)``, by the compiled rule both colonies' runs use
        (:func:`antpath._kernels.tau_max_of`)."""
        return _kernels.tau_max_of(float(q), float(rho), float(best_cost))

    def tau_min(self, tau_max: float, n_moves: int) -> float:
        """tau_min of a best tour of ``n_moves`` moves, by the compiled rule both colonies'
        runs use (:func:`antpath._kernels.tau_min_of`)."""
        return _kernels.tau_min_of(float(tau_max), self.p_best, self.branching, int(n_moves))


@dataclass(frozen=True)
class Construction(_Rule):
    """How a tour is built (paper sec. 3.2): tabu list, dead ends and a step cap.

    Parameters
    ----------
    dead_end : {"backtrack", "discard"}
        An ant with no allowed move steps back along its path (the dead cell stays tabu) or
        is discarded for this iteration.
    max_steps : int or None
        Moves (forward and back) an ant may make; ``None`` picks
        ``min(2 * free cells, max(20000, 1000 + 100 * octile(start, goal)))``.
    cap_factor : float or None
        Once a tour has arrived, an ant stops after ``cap_factor * moves of the best tour``
        steps (never more than ``max_steps``): with ``cap_factor`` >= sqrt(3) a tour that long
        cannot be cheaper than the best without climbing, and it bounds the walks of the ants
        that do not arrive -- the wandering tail of large maps.  ``None`` keeps ``max_steps``.
    """

    owner = "construction"
    dead_end: str = _param("backtrack", "what an ant does at a dead end", kind="choice",
                           choices=DEAD_END_POLICIES)
    max_steps: int | None = _param(None, "step cap of one ant", kind="int", optional=True)
    cap_factor: float | None = _param(
        2.0, "once a tour arrived, cap an ant at N x the best tour's moves",
        lo=0, lo_open=True, optional=True)


@dataclass(frozen=True)
class StopRule(_Rule):
    """When the colony stops: whichever criterion is met first.

    Parameters
    ----------
    iterations : int
        Iteration count M (Table 1: 50).
    patience : int or None
        Stop after this many iterations without improving the best cost.
    target_cost : float or None
        Stop once the best cost is at most this.
    time_limit : float or None
        Stop after this many seconds (checked between iterations).
    """

    owner = "stop"
    iterations: int = _param(50, "iterations M (Table 1: 50)", kind="int")
    patience: int | None = _param(None, "stop after N iterations without improvement",
                                  kind="int", optional=True)
    target_cost: float | None = _param(None, "stop once the best W is this low", lo=0,
                                       optional=True)
    time_limit: float | None = _param(None, "stop after this many seconds", lo=0,
                                      lo_open=True, optional=True)

    def compiled(self) -> tuple[float, int]:
        """``(target_cost, patience)`` as the compiled stop rule
        (:func:`antpath._kernels.stop_code`) takes them: ``-inf`` and 0 for none."""
        target = -math.inf if self.target_cost is None else float(self.target_cost)
        return target, self.patience or 0

    def reason(self, code: int, elapsed_s: float) -> str | None:
        """Why a run stops after an iteration, or ``None`` to go on: the compiled rule's
        answer ``code`` (target cost, patience), else the time limit after ``elapsed_s``
        seconds.  (Running out of iterations ends a run's loop itself.)"""
        if code:
            return _kernels.STOP_REASONS[code]
        if self.time_limit is not None and elapsed_s >= self.time_limit:
            return "time_limit"
        return None


@dataclass(frozen=True)
class LocalSearch(_Rule):
    """Improve the iteration-best path before it deposits (beyond the paper).

    The path is re-optimised exactly inside a corridor of the cells within ``radius`` (in
    cells, Chebyshev distance) of it, which can only lower its cost; the improved path then
    competes as the iteration's best.
    """

    owner = "local search"
    radius: int = _param(2, "exact re-optimisation of the iteration-best in a corridor of "
                            "radius N cells (beyond the paper)", kind="int", lo=0,
                         flat="local_search_radius", flag="--local-search")


@dataclass(frozen=True)
class Guidance(_Rule):
    """Visibility that sees around obstacles (beyond the paper; the ``guided`` preset).

    Replaces eq. 4's ``eta_j = 1 / d(j, goal)`` by ``1 / h_j`` with ``h_j`` the cost-to-go
    of j's block on a grid coarsened to blocks of ``block``³ cells (exact Dijkstra on the
    coarse graph, a block free when any of its cells is) plus j's distance to the block's
    centre (:mod:`antpath.colony.guidance`).  The run starts from the exact optimum inside
    the tube of cells within ``2 * block`` of the coarse route (its moves at tau_max, every
    other edge at tau_min, as if an ant had found it).  Paths are still tours or corridor
    optima, so no result is below the exact optimum.
    """

    owner = "guidance"
    block: int = _param(8, "coarse cost-to-go visibility on blocks of N cells a side "
                           "(beyond the paper)", kind="int", lo=1, flat="guide_block",
                        flag="--guide-block")


#: attribute of :class:`~antpath.colony.engine.AntColony` -> the rule type it holds, in the
#: order the flat parameters are listed
RULES: dict[str, type[_Rule]] = {
    "transition": Transition, "local_update": LocalUpdate, "global_update": GlobalUpdate,
    "bounds": MaxMinBounds, "construction": Construction, "stop": StopRule,
    "local_search": LocalSearch, "guidance": Guidance,
}
#: the rules a colony may go without (``None``): switched by a flat boolean of that name
OPTIONAL_RULES = ("local_update", "bounds", "local_search", "guidance")

#: the colony's own parameters, beside its rules' (checked by the colony itself)
COLONY_PARAMS: dict[str, Param] = {
    "ants": Param("number of ants m (Table 1: 31)", kind="int"),
    "tau0": Param("initial pheromone without MAX-MIN bounds", lo=0, lo_open=True,
                  optional=True),
}


def flat_params() -> dict[str, tuple[str, str, Param]]:
    """Flat parameter name -> (colony attribute, rule field, declaration), derived from the
    rules' declarations.

    Examples
    --------
    >>> flat_params()["rho"][:2], flat_params()["local_search_radius"][:2]
    (('global_update', 'rho'), ('local_search', 'radius'))
    """
    out = {}
    for attr, rule in RULES.items():
        for name, p in rule.params().items():
            out[p.flat or name] = (attr, name, p)
    return out
