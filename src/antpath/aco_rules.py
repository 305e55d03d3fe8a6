"""The rules an ant colony is composed of: small frozen option objects.

A colony variant is a choice of one object per rule, not a subclass.  Each object validates
its own fields and documents the paper's formula it stands for.  Pheromone follows the paper's
convention (eq. 7): ``tau <- rho * tau + delta_tau`` where ``rho`` is the *persistence*
(the fraction that survives one iteration), not the evaporation rate.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from .errors import InvalidParameterError

__all__ = [
    "Transition",
    "LocalUpdate",
    "GlobalUpdate",
    "MaxMinBounds",
    "Construction",
    "StopRule",
    "LocalSearch",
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


class _Rule:
    def to_dict(self) -> dict:
        return asdict(self)  # type: ignore[call-overload]

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]  # type: ignore[arg-type]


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

    alpha: float = 1.0
    beta: float = 5.0
    q0: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "alpha", _num("transition", "alpha", self.alpha, lo=0))
        object.__setattr__(self, "beta", _num("transition", "beta", self.beta, lo=0))
        object.__setattr__(self, "q0", _num("transition", "q0", self.q0, lo=0, hi=1))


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

    xi: float = 0.1
    tau0: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "xi", _num("local update", "xi", self.xi, lo=0, hi=1,
                                            lo_open=True, hi_open=True))
        object.__setattr__(self, "tau0", _num("local update", "tau0", self.tau0, lo=0,
                                              lo_open=True, allow_none=True))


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

    rho: float = 0.3
    q: float = 100.0
    model: str = "ant_cycle"
    depositors: str = "iteration_best"

    def __post_init__(self):
        object.__setattr__(self, "rho", _num("global update", "rho (persistence)", self.rho,
                                             lo=0, hi=1, lo_open=True, hi_open=True))
        object.__setattr__(self, "q", _num("global update", "q", self.q, lo=0, lo_open=True))
        _choice("global update", "model", self.model, DEPOSIT_MODELS)
        _choice("global update", "depositors", self.depositors, DEPOSITORS)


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

    p_best: float = 0.05
    branching: float = 5.0
    reinit_after: int | None = None

    def __post_init__(self):
        object.__setattr__(self, "p_best", _num("bounds", "p_best", self.p_best, lo=0, hi=1,
                                                lo_open=True, hi_open=True))
        object.__setattr__(self, "branching", _num("bounds", "branching", self.branching,
                                                   lo=1, lo_open=True))
        object.__setattr__(self, "reinit_after", _int("bounds", "reinit_after",
                                                      self.reinit_after, allow_none=True))

    def tau_max(self, q: float, rho: float, best_cost: float) -> float:
        return q / ((1.0 - rho) * best_cost)

    def tau_min(self, tau_max: float, n_moves: int) -> float:
        root = self.p_best ** (1.0 / max(n_moves, 1))
        return min(tau_max, tau_max * (1.0 - root) / ((self.branching - 1.0) * root))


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
        ``min(2 * free cells, 1000 + 100 * octile(start, goal))``.
    """

    dead_end: str = "backtrack"
    max_steps: int | None = None

    def __post_init__(self):
        _choice("construction", "dead_end", self.dead_end, DEAD_END_POLICIES)
        object.__setattr__(self, "max_steps", _int("construction", "max_steps",
                                                   self.max_steps, allow_none=True))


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

    iterations: int = 50
    patience: int | None = None
    target_cost: float | None = None
    time_limit: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "iterations", _int("stop", "iterations", self.iterations))
        object.__setattr__(self, "patience", _int("stop", "patience", self.patience,
                                                  allow_none=True))
        object.__setattr__(self, "target_cost", _num("stop", "target_cost", self.target_cost,
                                                     lo=0, allow_none=True))
        object.__setattr__(self, "time_limit", _num("stop", "time_limit", self.time_limit,
                                                    lo=0, lo_open=True, allow_none=True))


@dataclass(frozen=True)
class LocalSearch(_Rule):
    """Improve the iteration-best path before it deposits (beyond the paper).

    The path is re-optimised exactly inside a corridor of the cells within ``radius`` (in
    cells, Chebyshev distance) of it, which can only lower its cost; the improved path then
    competes as the iteration's best.
    """

    radius: int = 2

    def __post_init__(self):
        object.__setattr__(self, "radius", _int("local search", "radius", self.radius, lo=0))
