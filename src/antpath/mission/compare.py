"""Several planners on one query, measured against the exact optimum (``antpath compare``).

:func:`compare_on_map` loads the map, resolves the query, runs the planners
(:func:`antpath.study.compare.compare`), takes the exact optimum from an exact planner
among them or from a reference A* run, and validates every path -- the reference's too:
a path that breaks a rule is never handed out.  It writes nothing
(:func:`antpath.study.compare.write_compare` does).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..cost import CostModel
from ..exact import AStar
from ..io.maps import load_scene
from ..planners import EXACT_PLANNERS, on_first_compile
from ..problem import Problem
from ..result import Result
from ..study.compare import compare, compare_rows
from ..validate import validate_path
from .options import Endpoints

__all__ = ["Comparison", "compare_on_map"]


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """What :func:`compare_on_map` measured: the query, one Result per planner, the exact
    optimum W* (None when no path exists) and the table's rows."""

    problem: Problem
    results: list[Result]
    optimum: float | None
    rows: list[dict]

    @property
    def all_solved(self) -> bool:
        return all(r.solved for r in self.results)


def compare_on_map(map_source, endpoints: Endpoints, planners: Sequence[str], *,
                   corner: str = "strict", climb_weight: float = 1.0,
                   climb: str = "ascent", seed: int = 0, params: dict | None = None,
                   progress=None, executor=None,
                   on_compile: Callable[[], None] | None = None) -> Comparison:
    """Run each of ``planners`` once on the query, with ``seed``.

    ``params`` (``{"ants": 31}``) go to the colony planners; ``executor`` runs them side by
    side (:mod:`antpath.study.engine`; default this process, one after the other).
    ``on_compile()`` is called once if numba starts compiling a kernel in this process (the
    first run on a machine), before the wait.

    Raises
    ------
    PathInvalid
        A planner's (or the reference's) path breaks a rule.
    """
    scene = load_scene(map_source)
    start, goal = endpoints.resolve(scene, map_source=map_source, command="compare")
    problem = Problem(scene.grid, start, goal, corner=corner,
                      cost=CostModel(climb_weight=climb_weight, climb=climb))
    with on_first_compile(on_compile):
        results = compare(problem, planners, seed=seed, params=params, progress=progress,
                          executor=executor)
    ref = next((r for r in results if r.planner in EXACT_PLANNERS), None)
    checked = list(results)
    if ref is None:
        ref = AStar().solve(problem)
        checked.append(ref)
    for r in checked:
        if r.solved:
            validate_path(problem, r.path, r.cost)
    optimum = ref.cost if ref.solved else None
    return Comparison(problem=problem, results=results, optimum=optimum,
                      rows=compare_rows(results, optimum))
