"""The colony as a replanner: a preset solving the known map again after each change, with
the repair strategy for its memory as an explicit rule.

:class:`Repair` names what the colony keeps between two replans: ``restart`` (nothing -- a
cold start on the new map, Guntsch & Middendorf's restart strategy).  The warm strategies
(``keep`` the pheromone, ``reset`` it around the changed cells) need the colony engine to
start a run from a given pheromone store, which its public API does not offer yet; they are
refused here rather than faked.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..colony.presets import preset
from ..errors import InvalidParameterError
from ..validate import validate_path
from .known import KnownMap
from .replan import Plan

__all__ = ["Repair", "REPAIRS", "ColonyReplanner", "COLONY_PLANNERS"]

REPAIRS = ("restart",)
COLONY_PLANNERS = ("paper", "guided")


@dataclass(frozen=True)
class Repair:
    """What the colony keeps across a change of the map: ``strategy`` one of
    :data:`REPAIRS`."""

    strategy: str = "restart"

    def __post_init__(self):
        if self.strategy not in REPAIRS:
            raise InvalidParameterError(
                f"repair strategy must be one of {', '.join(REPAIRS)}, got {self.strategy!r}"
                " (warm strategies need a pheromone hook in the colony engine)")


class ColonyReplanner:
    """A colony preset (``paper`` or ``guided``, with ``params`` overriding its rules)
    solving the known map from the UAV's cell at every replan.  Its path is checked on the
    known map before it is used; ``expanded`` counts the ants' moves (their work)."""

    def __init__(self, known: KnownMap, name: str, *, seed: int = 0, params=None,
                 repair: Repair | None = None):
        if name not in COLONY_PLANNERS:
            raise InvalidParameterError(f"colony replanner must be one of "
                                        f"{', '.join(COLONY_PLANNERS)}, got {name!r}")
        self.known, self.name, self.seed = known, name, int(seed)
        self.repair = repair or Repair()
        self.colony = preset(name, **(params or {}))
        self._calls = 0

    def plan(self, start, changed: np.ndarray) -> Plan:
        t0 = time.perf_counter()
        problem = self.known.problem(start)
        seed = int(np.random.default_rng([self.seed, self._calls]).integers(2**62))
        self._calls += 1
        result = self.colony.solve(problem, seed=seed)
        seconds = time.perf_counter() - t0
        work = int(result.stats.get("iterations", 0)) * self.colony.ants
        if not result.solved:
            return Plan(np.empty((0, 3), np.int64), math.inf, work, seconds)
        validate_path(problem, result.path, result.cost)
        return Plan(np.asarray(result.path, np.int64), float(result.cost), work, seconds)

    def get_params(self) -> dict:
        return {"preset": self.name, "repair": self.repair.strategy,
                **self.colony.get_params()}
