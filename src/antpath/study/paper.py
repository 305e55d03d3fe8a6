"""The paper's study, measured: its modified colony against the traditional ones.

:func:`run_paper_experiment` reproduces the simulation study of the paper (§4) on the
built-in ``lab`` scene, both of its cases (cells 18 → 163 and 7 → 92): the traditional
algorithm (Ant System, ant-cycle deposit by every ant; and Ant Colony System, with its
local update) against the paper's modified algorithm, all with the same number of ants
and iterations, over many seeds.  Every number is measured here: the exact optimum W* of
each case comes from A*, and a run *succeeds* when its best cost equals W* within a
relative 1e-9.  Case 2 is also run with the climb weight k = 0, to see whether the
weight is what makes the UAV bypass the racks horizontally (the paper's Fig. 7).

:func:`antpath.study.report.write_report` turns the measurements into a Markdown report
with figures and a JSON file of every number; the verdicts on the paper's claims
(:mod:`antpath.study.claims`) are computed from the measurements, not written by hand.
"""

from __future__ import annotations

import platform
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..errors import InvalidParameterError
from ..exact import AStar
from ..io.maps import load_scene
from ..planners import EXACT_PLANNERS, planner_names
from ..problem import Problem
from ..result import Result, gap_to_optimum
from .claims import evaluate_claims
from .engine import run_results
from .spec import Rules
from .stats import (
    SUCCESS_RTOL,
    is_flat,
    is_optimal,
    max_z,
    run_curves,
    success_curve,
    summarise_runs,
)
from .tasks import grid_payload, query_task

__all__ = ["PAPER_VARIANTS", "VARIANT_TEXT", "Experiment", "check_variants",
           "distinct_planners", "n_runs", "run_paper_experiment"]

#: the modified algorithm first, then the traditional ones it is compared with
PAPER_VARIANTS = ("paper", "ant_system", "ant_colony_system")
VARIANT_TEXT = {
    "paper": "modified (paper §3.3): no local update, iteration-best deposit, MAX-MIN bounds",
    "ant_system": "traditional Ant System: ant-cycle deposit by every ant, no bounds",
    "ant_colony_system": "Ant Colony System: q0 rule, local update, best-so-far deposit",
    "max_min_ant_system": "MAX-MIN Ant System",
    "paper_ls": "paper + corridor local search (beyond the paper)",
}


def _run_record(r: Result, optimum: float) -> dict:
    return {
        "seed": r.seed, "status": r.status, "cost": r.cost, "length": r.length,
        "climb": r.climb, "success": is_optimal(r.cost, optimum),
        "gap": gap_to_optimum(r.cost, optimum) if r.solved else None,
        "best_iteration": r.stats.get("best_iteration"),
        "iterations": r.stats.get("iterations"), "stop_reason": r.stats.get("stop_reason"),
        "elapsed_s": r.elapsed_s, "flat": is_flat(r),
        "max_z": max_z(r), "path_cells": r.path_cells,
    }


@dataclass
class Experiment:
    """What :func:`run_paper_experiment` measured.

    Attributes
    ----------
    data : dict
        Every number (JSON-ready through :func:`antpath.result.to_json`).
    results : dict
        ``results[study][variant]`` is the list of colony Results over seeds, where
        ``study`` is ``"case1"``, ``"case2"`` or ``"case2_k0"``.
    reference : dict
        ``reference[study]`` is the exact A* Result of that study.
    """

    data: dict
    results: dict[str, dict[str, list[Result]]] = field(default_factory=dict)
    reference: dict[str, Result] = field(default_factory=dict)


def distinct_planners(names: Sequence[str], *, none: str) -> list[str]:
    """``names`` without repeats, in order; refused (with ``none``) when empty, and when
    one is not a planner, before any planner runs."""
    names = list(dict.fromkeys(names))
    if not names:
        raise InvalidParameterError(none)
    known = planner_names()
    for n in names:
        if n not in known:
            raise InvalidParameterError(f"unknown planner {n!r}; known: {', '.join(known)}")
    return names


def check_variants(variants: Sequence[str]) -> list[str]:
    """The distinct ``variants`` in order; refused unless they are at least two colony
    presets (the experiment compares the first with the others)."""
    variants = distinct_planners(variants, none="no variants to run")
    for v in variants:
        if v in EXACT_PLANNERS:
            raise InvalidParameterError(
                f"{v!r} is an exact planner; the experiment compares colony variants")
    if len(variants) < 2:
        raise InvalidParameterError(
            f"nothing to compare: the experiment compares the first variant with at least "
            f"one other, got only {variants[0]!r} (e.g. --variants "
            f"{variants[0]},{next(v for v in PAPER_VARIANTS if v != variants[0])})")
    return variants


def run_paper_experiment(*, seeds: int = 30, ants: int = 31, iterations: int = 50,
                         variants: Sequence[str] = PAPER_VARIANTS, scene: str = "lab",
                         corner: str = "strict", first_seed: int = 0,
                         progress=None, executor=None) -> Experiment:
    """Run the paper's study: each variant × case × seed, plus case 2 with k = 0.

    Parameters
    ----------
    seeds : int, default 30
        Runs per variant and case, with seeds ``first_seed .. first_seed + seeds - 1``.
    ants, iterations : int, default 31 and 50
        m and M of the paper's Table 1, the same for every variant.
    variants : sequence of str, default :data:`PAPER_VARIANTS`
        Colony presets; the first is the one whose claims are checked (``paper``).
    scene : str, default "lab"
        A scene with pairs ``case1`` and ``case2``.
    corner : {"strict", "loose"}, default "strict"
    progress : antpath.progress.Progress, optional
        Advanced once per run.
    executor : optional
        Where the runs go (:mod:`antpath.study.engine`: a process pool, a Dask cluster);
        default this process.  Every run is seeded, so the numbers do not depend on it.

    Returns
    -------
    Experiment
    """
    if seeds < 1:
        raise InvalidParameterError(f"seeds must be >= 1, got {seeds}")
    variants = check_variants(variants)
    sc = load_scene(scene)
    for case in ("case1", "case2"):
        if case not in sc.pairs:
            raise InvalidParameterError(f"scene {scene!r} has no pair {case!r}")
    # (study, pair, climb weight k, variants): case 2 again with k = 0, modified only
    studies = [("case1", "case1", 1.0, variants), ("case2", "case2", 1.0, variants),
               ("case2_k0", "case2", 0.0, [variants[0]])]
    exp = Experiment(data={})
    data = exp.data
    data["config"] = {
        "scene": scene, "seeds": seeds, "first_seed": first_seed, "ants": ants,
        "iterations": iterations, "variants": variants, "corner": corner,
        "success_rtol": SUCCESS_RTOL, "python": platform.python_version(),
    }
    data["studies"] = {}
    seed_list = list(range(first_seed, first_seed + seeds))
    payload = grid_payload(sc.grid)
    problems, tasks = {}, []
    for study, pair, k, study_variants in studies:
        start, goal = sc.pairs[pair]
        rules = Rules(corner=corner, climb_weight=k)
        problems[study] = Problem(sc.grid, start, goal, cost=rules.cost(), corner=corner)
        given = {"ants": ants, "iterations": iterations}
        tasks += [(study, v, query_task(scene, payload.key, study, start, goal, v, given,
                                        seed, rules))
                  for v in study_variants for seed in seed_list]
    for study in problems:
        ref = AStar().solve(problems[study])
        if not ref.solved:
            raise InvalidParameterError(f"{study}: no path exists ({ref.status})")
        exp.reference[study] = ref
    results = run_results([t for _, _, t in tasks], [problems[s] for s, _, _ in tasks],
                          [payload], executor, progress=progress)
    runs_of: dict[tuple[str, str], list[Result]] = {}
    for (study, v, _), r in zip(tasks, results, strict=True):
        runs_of.setdefault((study, v), []).append(r)
    for study, pair, k, study_variants in studies:
        exp.results[study] = {v: runs_of[(study, v)] for v in study_variants}
        data["studies"][study] = _study_entry(problems[study], exp.reference[study], pair, k,
                                              exp.results[study])
    data["claims"] = evaluate_claims(data)
    return exp


def _study_entry(problem: Problem, ref: Result, pair: str, k: float,
                 runs_of: dict[str, list[Result]]) -> dict:
    """One study's numbers: its query, the exact optimum and each variant's runs."""
    grid = problem.grid
    entry = {
        "pair": pair, "climb_weight": k,
        "start": list(problem.start), "goal": list(problem.goal),
        "start_cell": grid.cell_to_number(problem.start),
        "goal_cell": grid.cell_to_number(problem.goal),
        "optimum": {"cost": ref.cost, "length": ref.length, "climb": ref.climb,
                    "path_cells": ref.path_cells, "flat": is_flat(ref),
                    "max_z": max_z(ref)},
        "variants": {},
    }
    for v, runs in runs_of.items():
        entry["variants"][v] = {
            "description": VARIANT_TEXT.get(v, v),
            "params": runs[0].params,
            "summary": summarise_runs(runs, ref.cost),
            "curves": run_curves(runs),
            "success_curve": success_curve(runs, ref.cost),
            "runs": [_run_record(r, ref.cost) for r in runs],
        }
    return entry


def n_runs(seeds: int, variants: Sequence[str] = PAPER_VARIANTS) -> int:
    """How many colony runs :func:`run_paper_experiment` makes."""
    return seeds * (2 * len(set(variants)) + 1)
