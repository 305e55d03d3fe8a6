"""The planner table: every planner by name, behind one ``solve(problem, *, seed=)`` interface.

The table is written out here from its two sources -- the exact planners of
:mod:`antpath.exact` and the colony presets of :mod:`antpath.colony.presets` -- so it reads
one way: this module imports them, nothing registers itself here.

Examples
--------
>>> planner_names()[:3]
['astar', 'dijkstra', 'paper']
>>> make_planner("paper", ants=5).get_params()["ants"]
5
"""

from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import contextmanager

import numpy as np

from .colony.engine import AntColony
from .colony.presets import PRESETS, preset
from .errors import InvalidParameterError
from .exact import AStar, Dijkstra
from .grid import VoxelGrid
from .problem import Problem

__all__ = ["EXACT_PLANNERS", "PLANNERS", "is_colony", "make_planner", "on_first_compile",
           "planner_names", "register_planner", "warm_up"]

#: the exact planners: they prove a path optimal, or that none exists
EXACT_PLANNERS = ("astar", "dijkstra")


def _preset_factory(name: str) -> Callable[..., AntColony]:
    def make(**params) -> AntColony:
        return preset(name, **params)
    make.__name__ = f"make_{name}"
    return make


def make_aco(preset_name: str = "paper", **params) -> AntColony:
    """Planner ``aco``: the colony preset ``preset_name`` with parameters changed."""
    return preset(preset_name, **params)


#: name -> factory(**params) returning an object with ``solve(problem, *, seed, callback)``
PLANNERS: dict[str, Callable] = {
    "astar": AStar,
    "dijkstra": Dijkstra,
    **{name: _preset_factory(name) for name in PRESETS},
    "aco": make_aco,
}


def register_planner(name: str, factory: Callable) -> None:
    """Make a planner of your own available under ``name`` (antpath's own planners are all
    in the table above; nothing inside antpath calls this)."""
    PLANNERS[name] = factory


def planner_names() -> list[str]:
    """Every planner name, exact ones first."""
    return list(PLANNERS)


def is_colony(name: str) -> bool:
    """Whether ``name`` is a colony planner (a preset or ``aco``), which takes colony
    parameters and a seed."""
    return name in PLANNERS and name not in EXACT_PLANNERS


def make_planner(name: str, **params):
    """Build the planner ``name`` with keyword parameters ``params``."""
    if name not in PLANNERS:
        raise InvalidParameterError(
            f"unknown planner {name!r}; known: {', '.join(PLANNERS)}")
    return PLANNERS[name](**params)


def warm_up(planner, problem: Problem, *, on_compile: Callable[[], None] | None = None
            ) -> float:
    """Solve a 3-cell problem under ``problem``'s rules with ``planner``, so that compiling
    (or loading from numba's disk cache) the kernels is not timed as part of the real run.
    A colony that may walk its ants on several threads on ``problem`` warms up that kernel
    too (:meth:`AntColony.may_share_ants`).

    ``on_compile()`` is called once, as soon as numba starts compiling a kernel (none is in
    its disk cache yet): before the wait, so that a caller can say why it waits.  Loading
    from the cache calls nothing, however long it takes.

    Returns the seconds it took.
    """
    t0 = time.perf_counter()
    tiny = Problem(VoxelGrid(np.zeros((3, 1, 1), bool)), (0, 0, 0), (2, 0, 0),
                   cost=problem.cost, corner=problem.corner)
    with on_first_compile(on_compile):
        planner.solve(tiny, seed=0)
        if isinstance(planner, AntColony) and planner.may_share_ants(problem):
            planner.solve(tiny, seed=0, threads=2)
    return time.perf_counter() - t0


@contextmanager
def on_first_compile(callback: Callable[[], None] | None):
    """Call ``callback`` at the first compilation that numba starts inside the block
    (numba's event API: ``numba:compile`` is emitted only when a kernel is compiled, not
    when it is loaded from the cache)."""
    if callback is None:
        yield
        return
    from numba.core import event

    class _First(event.Listener):
        fired = False

        def on_start(self, ev):
            if not self.fired:
                self.fired = True
                callback()

        def on_end(self, ev):
            pass

    listener = _First()
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)
