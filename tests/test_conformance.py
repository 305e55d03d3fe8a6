"""One conformance suite run over every planner, exact and colony (scikit-learn style).

Every planner must return valid paths whose reported cost equals the recomputed cost,
reproduce itself from a seed, leave the problem untouched, and never call an unreachable
goal "solved".
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import antpath as ap
import antpath.result
from antpath.planners import make_planner, planner_names
from helpers import lab

# Colony presets run small here; their full-size behaviour is tested in test_colony.py.
SMALL = {"ants": 8, "iterations": 12}
PLANNERS = [n for n in planner_names() if n != "aco"]


def build(name: str):
    if name in ("astar", "dijkstra"):
        return make_planner(name)
    return make_planner(name, **SMALL)


def test_every_preset_is_in_the_suite():
    assert {"astar", "dijkstra", "paper", "ant_system", "ant_colony_system",
            "max_min_ant_system"} <= set(PLANNERS)


def random_problem(rng: np.random.Generator, corner: str, climb_weight: float):
    shape = tuple(int(s) for s in rng.integers(3, 7, size=3))
    occ = rng.random(shape) < rng.uniform(0.0, 0.35)
    free = np.argwhere(~occ)
    if len(free) < 2:
        occ[:] = False
        free = np.argwhere(~occ)
    i, j = rng.choice(len(free), size=2, replace=False)
    grid = ap.VoxelGrid(occ, cell_size=float(rng.choice([0.5, 1.0, 2.0])))
    return ap.Problem(grid, tuple(free[i]), tuple(free[j]),
                      cost=ap.CostModel(climb_weight, climb=str(rng.choice(["ascent", "abs"]))),
                      corner=corner)


def snapshot(problem: ap.Problem):
    return (problem.grid.occupancy.copy(), problem.start, problem.goal, problem.corner,
            problem.cost, problem.blocked.copy(), problem.move_costs.copy())


def same_snapshot(a, b) -> bool:
    return (np.array_equal(a[0], b[0]) and a[1:5] == b[1:5] and np.array_equal(a[5], b[5])
            and np.array_equal(a[6], b[6]))


@pytest.mark.parametrize("name", PLANNERS)
@pytest.mark.parametrize("corner", ["strict", "loose"])
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), k=st.sampled_from([0.0, 1.0, 2.5]))
def test_planner_conformance(name, corner, seed, k):
    rng = np.random.default_rng(seed)
    problem = random_problem(rng, corner, k)
    before = snapshot(problem)
    planner = build(name)
    exact = ap.AStar().solve(problem)
    result = planner.solve(problem, seed=seed % 1000)
    assert same_snapshot(before, snapshot(problem)), "the planner modified the problem"
    assert result.status in ("solved", "no_path", "not_found")
    assert result.seed == seed % 1000
    assert isinstance(result.params, dict)
    if exact.status == "no_path":
        assert result.status != "solved"
        assert len(result.path) == 0
        return
    if result.status != "solved":
        assert name not in ("astar", "dijkstra"), "an exact planner missed a reachable goal"
        return
    recomputed = ap.validate_path(problem, result.path, result.cost)
    parts = problem.cost.path_cost(result.path, problem.grid.cell_size)
    assert math.isclose(result.length, parts.length, rel_tol=1e-12, abs_tol=1e-12)
    assert math.isclose(result.climb, parts.climb, rel_tol=1e-12, abs_tol=1e-12)
    assert math.isclose(recomputed, result.cost, rel_tol=1e-9, abs_tol=1e-9)
    # nobody beats the exact optimum
    assert result.cost >= exact.cost - 1e-9 * max(1.0, exact.cost)
    if name in ("astar", "dijkstra"):
        assert math.isclose(result.cost, exact.cost, rel_tol=1e-9, abs_tol=1e-9)


@pytest.mark.parametrize("name", PLANNERS)
def test_same_seed_same_result(name):
    problem = lab("case2")
    a = build(name).solve(problem, seed=123)
    b = build(name).solve(problem, seed=123)
    assert a.status == b.status
    assert np.array_equal(a.path, b.path)
    assert a.cost == b.cost
    assert a.params == b.params
    assert a.history.keys() == b.history.keys()
    for key in a.history:
        np.testing.assert_array_equal(a.history[key], b.history[key])


@pytest.mark.parametrize("name", PLANNERS)
def test_unreachable_goal_is_never_solved(name):
    occ = np.zeros((5, 5, 3), bool)
    occ[2, :, :] = True  # a full wall splits the room
    problem = ap.Problem(ap.VoxelGrid(occ), (0, 0, 0), (4, 4, 2))
    result = build(name).solve(problem, seed=0)
    assert result.status != "solved"
    assert len(result.path) == 0
    assert math.isnan(result.cost)
    if name in ("astar", "dijkstra"):
        assert result.status == "no_path"
    else:
        assert result.status == "not_found"


@pytest.mark.parametrize("name", PLANNERS)
def test_result_records_seed_params_and_serialises(name):
    import json

    problem = lab("case1")
    result = build(name).solve(problem, seed=7)
    data = json.loads(ap.result.to_json(result.to_dict()))
    assert data["seed"] == 7
    assert data["planner"] == name
    assert data["status"] == "solved"
    assert data["path_cells"][0] == 18 and data["path_cells"][-1] == 163
    assert len(data["path"]) == len(data["path_m"]) == len(data["path_cells"])
    if name not in ("astar", "dijkstra"):
        assert data["params"]["ants"] == SMALL["ants"]
        assert data["params"]["iterations"] == SMALL["iterations"]
        assert len(data["history"]["best_cost"]) == data["stats"]["iterations"]


def test_warm_up_says_when_numba_compiles_and_stays_silent_when_it_does_not():
    """``on_compile`` is called once, when a compilation starts (before the wait), and not
    at all when every kernel is ready -- however long the warm-up takes."""
    import numba

    from antpath.planners import warm_up

    @numba.njit  # never cached: its first call compiles
    def fresh(x):
        return x + 1

    class Planner:
        def solve(self, problem, *, seed=None):
            fresh(1)
            fresh(2.5)   # a second compilation in the same warm-up: still one call

    said = []
    warm_up(Planner(), lab("case1"), on_compile=lambda: said.append("first"))
    assert said == ["first"]
    warm_up(Planner(), lab("case1"), on_compile=lambda: said.append("again"))
    assert said == ["first"]
