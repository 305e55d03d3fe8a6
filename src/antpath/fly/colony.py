"""The colony as a replanner: a preset solving the known map again after each change, and
what it remembers of its previous run -- the repair strategy -- as an explicit rule.

A colony's memory is its pheromone store.  After the map changed, a repair rule says what
of it the next run starts from (Guntsch & Middendorf's strategies for dynamic problems):

=============  ============================================================================
:class:`Restart`  nothing: every replan is a cold run on the new map
:class:`Reset`    the store, but the out-edges of every cell within ``radius`` cells
                  (Chebyshev) of a changed cell go back to the cold start's value (tau_max
                  of the new query's lower bound, or tau0 without bounds)
:class:`Keep`     the whole store
=============  ============================================================================

No rule can lead an ant into a cell now occupied: the ants' legal moves come from the known
map's :class:`~antpath.space.Space`, whose blocked table and legal-move cache change with
the map, whatever the pheromone says.  The run's best tour and MAX-MIN bounds start unset
on each replan (the old best cost belongs to the old map); the bounds follow the first
tour found and clamp the kept pheromone from the first update on
(:meth:`~antpath.colony.engine.AntColony.solve_with_pheromone`).  The default,
:data:`DEFAULT_REPAIR`, was chosen by ``benchmarks/fly_colony.py`` (docs/benchmarks.md).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import _kernels
from ..colony.presets import preset
from ..errors import InvalidParameterError
from ..validate import validate_path
from .known import KnownMap
from .replan import Plan

__all__ = ["Repair", "Restart", "Reset", "Keep", "REPAIRS", "DEFAULT_REPAIR", "repair_rule",
           "ColonyReplanner", "COLONY_PLANNERS"]

COLONY_PLANNERS = ("paper", "guided")


@dataclass(frozen=True)
class Restart:
    """Forget the pheromone: every replan is a cold start (the restart strategy)."""

    name: ClassVar[str] = "restart"

    def repair(self, pheromone, known: KnownMap, changed: np.ndarray, value: float):
        """The store the next run starts from: none."""
        return None

    def to_dict(self) -> dict:
        return {"repair": self.name}


@dataclass(frozen=True)
class Reset:
    """Keep the pheromone but around the change: the out-edges of every cell within
    ``radius`` cells (Chebyshev distance) of a changed cell are reset to the cold start's
    value."""

    radius: int = 2
    name: ClassVar[str] = "reset"
    #: the largest radius a rule takes
    MAX_RADIUS: ClassVar[int] = 64

    def __post_init__(self):
        r = self.radius
        top = self.MAX_RADIUS
        if isinstance(r, bool) or not isinstance(r, int | np.integer) or not 0 <= r <= top:
            raise InvalidParameterError(f"reset radius must be a whole number in 0..{top}, "
                                        f"got {r!r}")

    def repair(self, pheromone, known: KnownMap, changed: np.ndarray, value: float):
        """``pheromone`` (changed in place) with the rows around ``changed`` reset to
        ``value``."""
        changed = np.asarray(changed, np.int64).reshape(-1, 3)
        if len(changed) == 0:
            return pheromone
        r = self.radius
        axis = np.arange(-r, r + 1)
        cube = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
        near = (changed[:, None, :] + cube[None, :, :]).reshape(-1, 3)
        inside = ((near >= 0) & (near < np.asarray(known.space.shape))).all(axis=1)
        flat = np.unique(known.to_flat(near[inside])).astype(np.int64)
        return _kernels.reset_rows(pheromone, flat, float(value))

    def to_dict(self) -> dict:
        return {"repair": self.name, "repair_radius": int(self.radius)}


@dataclass(frozen=True)
class Keep:
    """Keep all the pheromone; cells now occupied are never entered because the known
    map's legal moves say so."""

    name: ClassVar[str] = "keep"

    def repair(self, pheromone, known: KnownMap, changed: np.ndarray, value: float):
        """``pheromone`` as it is."""
        return pheromone

    def to_dict(self) -> dict:
        return {"repair": self.name}


Repair = Restart | Reset | Keep
#: the repair rules by name
REPAIRS = {"restart": Restart, "reset": Reset, "keep": Keep}
#: the rule a colony replanner uses unless told, chosen by ``benchmarks/fly_colony.py``
#: (docs/benchmarks.md): of 270 ``paper`` events it needed fewer iterations than a cold
#: start on 25 and more on 7 (``keep``: 38 and 19, and a median of 17 iterations against 5
#: when a door closes on the lab's old best path); ``guided`` ties on all but two events
DEFAULT_REPAIR = Reset(2)


def repair_rule(name: str, *, radius: int | None = None) -> Repair:
    """The repair rule ``name`` (one of :data:`REPAIRS`); ``radius`` only for ``reset``.

    Examples
    --------
    >>> repair_rule("reset", radius=3), repair_rule("keep")
    (Reset(radius=3), Keep())
    """
    if name not in REPAIRS:
        raise InvalidParameterError(f"repair strategy must be one of {', '.join(REPAIRS)}, "
                                    f"got {name!r}")
    if radius is not None and name != "reset":
        raise InvalidParameterError(f"a radius applies to the reset strategy only, not "
                                    f"{name!r}")
    return Reset(radius) if name == "reset" and radius is not None else REPAIRS[name]()


class ColonyReplanner:
    """A colony preset (``paper`` or ``guided``, with ``params`` overriding its rules)
    solving the known map from the UAV's cell at every replan, starting from the pheromone
    its previous replan left as ``repair`` (default :data:`DEFAULT_REPAIR`) repairs it.  Its
    path is checked on the known map before it is used; ``expanded`` counts the ants' tours
    (iterations x ants)."""

    def __init__(self, known: KnownMap, name: str, *, seed: int = 0, params=None,
                 repair: Repair | None = None):
        if name not in COLONY_PLANNERS:
            raise InvalidParameterError(f"colony replanner must be one of "
                                        f"{', '.join(COLONY_PLANNERS)}, got {name!r}")
        if repair is not None and not isinstance(repair, tuple(REPAIRS.values())):
            raise InvalidParameterError(f"repair must be one of Restart, Reset, Keep, got "
                                        f"{repair!r}")
        self.known, self.name, self.seed = known, name, int(seed)
        self.repair = repair if repair is not None else DEFAULT_REPAIR
        self.colony = preset(name, **(params or {}))
        self._calls = 0
        self._store = None      # the pheromone the last run handed back
        #: the last run's Result (its history, for benchmarks and tests)
        self.last = None

    def plan(self, start, changed: np.ndarray) -> Plan:
        t0 = time.perf_counter()
        problem = self.known.problem(start)
        seed = int(np.random.default_rng([self.seed, self._calls]).integers(2**62))
        self._calls += 1
        warm = None
        if self._store is not None:
            warm = self.repair.repair(self._store, self.known, changed,
                                      self.colony.initial_pheromone(problem))
        result, store = self.colony.solve_with_pheromone(problem, warm, seed=seed)
        self._store = None if isinstance(self.repair, Restart) else store
        self.last = result
        seconds = time.perf_counter() - t0
        work = int(result.stats.get("iterations", 0)) * self.colony.ants
        if not result.solved:
            return Plan(np.empty((0, 3), np.int64), math.inf, work, seconds)
        validate_path(problem, result.path, result.cost)
        return Plan(np.asarray(result.path, np.int64), float(result.cost), work, seconds)

    def get_params(self) -> dict:
        return {"preset": self.name, **self.repair.to_dict(), **self.colony.get_params()}
