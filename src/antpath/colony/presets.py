"""Named colony variants, each a choice of rule objects for one :class:`AntColony` engine.

=====================  ===================================================================
``paper``              The paper's modified algorithm (sec. 3.3) with Table 1's defaults:
                       m = 31, M = 50, α = 1, β = 5, ρ = 0.3, Q = 100, q0 = 0.5; no local
                       update, only the iteration-best deposits (ant-cycle Q/W), pheromone
                       clamped to [tau_min, tau_max] and started at tau_max.  The climb
                       weight k = 1 belongs to the problem's cost model.
``ant_system``         Dorigo's Ant System, the paper's "traditional" algorithm: every ant
                       that reached the goal deposits Q/W (ant-cycle), no bounds, no q0.
``ant_colony_system``  ACS in this engine: q0 = 0.9, local update ξ = 0.1 towards tau0,
                       best-so-far deposit, persistence ρ = 0.9.
``max_min_ant_system`` MMAS: iteration-best deposit, bounds, ρ = 0.8, re-initialisation
                       after 20 iterations without improvement.
``paper_ls``           Beyond the paper: ``paper`` plus exact re-optimisation of the
                       iteration-best path inside a corridor of radius 2 cells.
``guided``             Beyond the paper: ``paper_ls`` with the visibility of a coarse
                       cost-to-go field (blocks of 8³ cells) that sees around obstacles, the
                       search started from the optimum in a tube round the coarse route.
=====================  ===================================================================
"""

from __future__ import annotations

from ..errors import InvalidParameterError
from .engine import AntColony
from .rules import (
    Construction,
    GlobalUpdate,
    LocalUpdate,
    MaxMinBounds,
    StopRule,
    Transition,
)

__all__ = ["PRESETS", "preset", "preset_names"]


def _paper() -> AntColony:
    return AntColony(
        name="paper", ants=31,
        transition=Transition(alpha=1.0, beta=5.0, q0=0.5),
        global_update=GlobalUpdate(rho=0.3, q=100.0, model="ant_cycle",
                                   depositors="iteration_best"),
        local_update=None, bounds=MaxMinBounds(), construction=Construction(),
        stop=StopRule(iterations=50))


def _ant_system() -> AntColony:
    return AntColony(
        name="ant_system", ants=31,
        transition=Transition(alpha=1.0, beta=5.0, q0=0.0),
        global_update=GlobalUpdate(rho=0.3, q=100.0, model="ant_cycle", depositors="all"),
        local_update=None, bounds=None, construction=Construction(),
        stop=StopRule(iterations=50))


def _ant_colony_system() -> AntColony:
    return AntColony(
        name="ant_colony_system", ants=31,
        transition=Transition(alpha=1.0, beta=5.0, q0=0.9),
        global_update=GlobalUpdate(rho=0.9, q=100.0, model="ant_cycle",
                                   depositors="best_so_far"),
        local_update=LocalUpdate(xi=0.1), bounds=None, construction=Construction(),
        stop=StopRule(iterations=50))


def _max_min_ant_system() -> AntColony:
    return AntColony(
        name="max_min_ant_system", ants=31,
        transition=Transition(alpha=1.0, beta=5.0, q0=0.0),
        global_update=GlobalUpdate(rho=0.8, q=100.0, model="ant_cycle",
                                   depositors="iteration_best"),
        local_update=None, bounds=MaxMinBounds(reinit_after=20),
        construction=Construction(), stop=StopRule(iterations=50))


def _paper_ls() -> AntColony:
    return _paper().with_params(name="paper_ls", local_search=True,
                                local_search_radius=2)


def _guided() -> AntColony:
    return _paper().with_params(name="guided", local_search=True, local_search_radius=2,
                                guidance=True, guide_block=8, patience=5)


PRESETS = {
    "paper": _paper,
    "ant_system": _ant_system,
    "ant_colony_system": _ant_colony_system,
    "max_min_ant_system": _max_min_ant_system,
    "paper_ls": _paper_ls,
    "guided": _guided,
}


def preset_names() -> list[str]:
    return list(PRESETS)


def preset(name: str, **params) -> AntColony:
    """The colony preset ``name`` with some parameters changed (flat names, see
    :meth:`AntColony.get_params`).

    Examples
    --------
    >>> preset("paper").get_params()["ants"], preset("paper", ants=10).get_params()["ants"]
    (31, 10)
    """
    if name not in PRESETS:
        raise InvalidParameterError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
    colony = PRESETS[name]()
    return colony.with_params(**params) if params else colony
