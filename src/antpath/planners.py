"""Planner registry: every planner by name, behind one ``solve(problem, *, seed=)`` interface."""

from __future__ import annotations

from collections.abc import Callable

from .errors import InvalidParameterError
from .exact import AStar, Dijkstra

__all__ = ["PLANNERS", "make_planner", "planner_names", "register_planner"]

#: name -> factory(**params) returning an object with ``solve(problem, *, seed, callback)``
PLANNERS: dict[str, Callable] = {
    "astar": AStar,
    "dijkstra": Dijkstra,
}


def register_planner(name: str, factory: Callable) -> None:
    """Make ``factory`` available under ``name`` (used by the colony module)."""
    PLANNERS[name] = factory


def planner_names() -> list[str]:
    return list(PLANNERS)


def make_planner(name: str, **params):
    """Build the planner ``name`` with keyword parameters ``params``."""
    if name not in PLANNERS:
        raise InvalidParameterError(
            f"unknown planner {name!r}; known: {', '.join(PLANNERS)}")
    return PLANNERS[name](**params)


# The colony presets register themselves; imported last to keep the dependency one-way.
from . import presets as _presets  # noqa: E402,F401
