"""A* and Dijkstra: exact optima on hand-made maps and against an independent oracle."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import (
    AStar,
    CostModel,
    Dijkstra,
    Problem,
    Result,
    VoxelGrid,
    cost_to_go,
    validate_path,
)
from graph_oracle import distances_from, distances_to
from helpers import grid

R2, R3 = math.sqrt(2), math.sqrt(3)
PLANNERS = [AStar, Dijkstra]


def solve_both(problem):
    """Solve with both exact planners, check they agree and that the path is valid."""
    results = [cls().solve(problem) for cls in PLANNERS]
    a, d = results
    assert a.status == d.status
    if a.solved:
        assert a.cost == pytest.approx(d.cost, rel=1e-12)
        for r in results:
            validate_path(problem, r.path, r.cost)
            parts = problem.cost.path_cost(r.path, problem.grid.cell_size)
            assert r.length == pytest.approx(parts.length, rel=1e-12)
            assert r.climb == pytest.approx(parts.climb, rel=1e-12)
            assert r.cost == pytest.approx(r.length + problem.cost.climb_weight * r.climb,
                                           rel=1e-12)
    return a


# ------------------------------------------------------------------ worked by hand
def test_straight_corridor():
    r = solve_both(Problem(grid((5, 1, 1)), (0, 0, 0), (4, 0, 0)))
    assert r.status == "solved" and r.cost == pytest.approx(4.0)
    assert r.path.tolist() == [[x, 0, 0] for x in range(5)]


def test_planar_diagonal():
    r = solve_both(Problem(grid((3, 3, 1)), (0, 0, 0), (2, 2, 0)))
    assert r.cost == pytest.approx(2 * R2)
    assert r.path.tolist() == [[0, 0, 0], [1, 1, 0], [2, 2, 0]]


def test_space_diagonal_pays_the_climb():
    r = solve_both(Problem(grid((3, 3, 3)), (0, 0, 0), (2, 2, 2),
                           cost=CostModel(1.5)))
    assert r.length == pytest.approx(2 * R3)
    assert r.climb == pytest.approx(2.0)
    assert r.cost == pytest.approx(2 * R3 + 3.0)


def test_descending_is_free_under_ascent_but_not_under_abs():
    down = ((0, 0, 2), (0, 0, 0))
    asc = solve_both(Problem(grid((1, 1, 3)), *down, cost=CostModel(5.0, "ascent")))
    ab = solve_both(Problem(grid((1, 1, 3)), *down, cost=CostModel(5.0, "abs")))
    assert asc.cost == pytest.approx(2.0) and asc.climb == 0.0
    assert ab.cost == pytest.approx(12.0) and ab.climb == pytest.approx(2.0)


def test_corner_cutting_2d():
    g = grid((2, 2, 1), blocked=[(1, 0, 0)])
    strict = solve_both(Problem(g, (0, 0, 0), (1, 1, 0)))
    loose = solve_both(Problem(g, (0, 0, 0), (1, 1, 0), corner="loose"))
    assert strict.cost == pytest.approx(2.0)
    assert strict.path.tolist() == [[0, 0, 0], [0, 1, 0], [1, 1, 0]]
    assert loose.cost == pytest.approx(R2)
    assert loose.path.tolist() == [[0, 0, 0], [1, 1, 0]]


def test_corner_cutting_3d():
    g = grid((2, 2, 2), blocked=[(1, 0, 0)])
    strict = solve_both(Problem(g, (0, 0, 0), (1, 1, 1)))
    loose = solve_both(Problem(g, (0, 0, 0), (1, 1, 1), corner="loose"))
    assert strict.length == pytest.approx(1 + R2) and strict.cost == pytest.approx(2 + R2)
    assert loose.length == pytest.approx(R3) and loose.cost == pytest.approx(1 + R3)


def test_a_diagonal_gap_is_passable_only_under_the_loose_rule():
    g = grid((2, 2, 1), blocked=[(1, 0, 0), (0, 1, 0)])
    for cls in PLANNERS:
        r = cls().solve(Problem(g, (0, 0, 0), (1, 1, 0)))
        assert r.status == "no_path"
        assert r.path.shape == (0, 3)
        assert math.isnan(r.cost) and math.isnan(r.length) and math.isnan(r.climb)
        assert not r.solved
    assert solve_both(Problem(g, (0, 0, 0), (1, 1, 0), corner="loose")).cost == \
        pytest.approx(R2)


def test_walled_off_goal_is_no_path():
    g = grid((5, 3, 2), blocked=[(2, y, z) for y in range(3) for z in range(2)])
    for corner in ("strict", "loose"):
        for cls in PLANNERS:
            assert cls().solve(Problem(g, (0, 1, 0), (4, 1, 1), corner=corner)).status \
                == "no_path"


def wall_scene():
    """A low wall across x = 1 with a floor gap at y = 4; the room is 2 cells high.

    Over the wall (strict rule): up 1, across 2, down 1 -> L = 4, h = 1, W = 4 + k.
    Around it on the floor: 4 along y, 2 along x, 4 back -> L = 10, h = 0 (no diagonal
    helps: each one would cut the wall's end cell (1, 3, 0)).
    """
    return grid((3, 5, 2), blocked=[(1, y, 0) for y in range(4)])


@pytest.mark.parametrize("k, L, h", [(0.0, 4.0, 1.0), (5.5, 4.0, 1.0), (6.5, 10.0, 0.0),
                                     (100.0, 10.0, 0.0)])
def test_climb_weight_decides_over_or_around(k, L, h):
    r = solve_both(Problem(wall_scene(), (0, 0, 0), (2, 0, 0), cost=CostModel(k)))
    assert r.length == pytest.approx(L)
    assert r.climb == pytest.approx(h)
    assert r.cost == pytest.approx(L + k * h)
    assert (r.path[:, 2].max() == 0) == (h == 0)


def test_start_equals_goal():
    for cls in PLANNERS:
        r = cls().solve(Problem(grid((2, 2, 2)), (1, 1, 1), (1, 1, 1)))
        assert r.status == "solved"
        assert r.path.tolist() == [[1, 1, 1]]
        assert r.cost == 0.0 and r.length == 0.0 and r.climb == 0.0


@pytest.mark.parametrize("cs", [0.1, 1.0, 2.5])
def test_costs_scale_with_cell_size(cs):
    base = solve_both(Problem(wall_scene(), (0, 0, 0), (2, 0, 0)))
    g = wall_scene().with_occupancy(wall_scene().occupancy)
    g = VoxelGrid(g.occupancy, cell_size=cs, origin=(3, 3, 3))
    r = solve_both(Problem(g, (0, 0, 0), (2, 0, 0)))
    assert r.cost == pytest.approx(cs * base.cost)
    assert r.length == pytest.approx(cs * base.length)
    assert r.climb == pytest.approx(cs * base.climb)
    np.testing.assert_allclose(r.path_m, (r.path + 0.5) * cs + 3)


# ------------------------------------------------------------------ the planner interface
@pytest.mark.parametrize("cls, name", [(AStar, "astar"), (Dijkstra, "dijkstra")])
def test_result_record(cls, name):
    p = Problem(wall_scene(), (0, 0, 0), (2, 0, 0))
    r = cls().solve(p, seed=42)
    assert isinstance(r, Result)
    assert r.planner == name == cls.name
    assert r.problem is p
    assert r.seed == 42
    assert r.params == {} == cls().get_params()
    assert r.history == {}
    assert r.stats["expanded"] >= len(r.path)
    assert r.elapsed_s >= 0
    assert r.path.dtype.kind == "i" and r.path.shape[1] == 3
    assert repr(cls()) == f"{cls.__name__}()"


@pytest.mark.parametrize("cls", PLANNERS)
def test_solve_is_repeatable_and_leaves_the_problem_alone(cls):
    p = Problem(wall_scene(), (0, 0, 0), (2, 0, 0), cost=CostModel(0.0))
    blocked = p.blocked.copy()
    costs = p.move_costs.copy()
    a, b = cls().solve(p, seed=1), cls().solve(p, seed=2)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.cost == b.cost
    np.testing.assert_array_equal(p.blocked, blocked)
    np.testing.assert_array_equal(p.move_costs, costs)


def test_astar_expands_no_more_than_dijkstra():
    p = Problem(grid((12, 12, 4), blocked=[(6, y, z) for y in range(10) for z in range(4)]),
                (0, 0, 0), (11, 0, 0))
    assert AStar().solve(p).stats["expanded"] <= Dijkstra().solve(p).stats["expanded"]


# ------------------------------------------------------------------ against the oracle
maps = st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)).flatmap(
    lambda s: arrays(bool, s, elements=st.sampled_from([False, False, True])))
costs = st.builds(CostModel, st.sampled_from([0.0, 0.5, 1.0, 4.0]),
                  st.sampled_from(["ascent", "abs"]))


@settings(max_examples=80, deadline=None)
@given(maps, costs, st.sampled_from(["strict", "loose"]), st.sampled_from([1.0, 0.5]),
       st.data())
def test_exact_planners_match_the_oracle(occ, cost, corner, cs, data):
    free = np.argwhere(~occ)
    assume(len(free) >= 1)
    start = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    goal = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    p = Problem(VoxelGrid(occ, cell_size=cs), start, goal, cost=cost, corner=corner)
    oracle = distances_from(occ, start, corner=corner, climb_weight=cost.climb_weight,
                            climb=cost.climb, cell_size=cs)[goal]
    r = solve_both(p)
    if np.isinf(oracle):
        assert r.status == "no_path"
    else:
        assert r.status == "solved"
        assert r.cost == pytest.approx(oracle, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(maps, costs, st.sampled_from(["strict", "loose"]), st.data())
def test_cost_to_go_matches_the_oracle(occ, cost, corner, data):
    free = np.argwhere(~occ)
    assume(len(free) >= 1)
    goal = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    p = Problem(VoxelGrid(occ), goal, goal, cost=cost, corner=corner)
    ctg = cost_to_go(p)
    assert ctg.shape == occ.shape
    oracle = distances_to(occ, goal, corner=corner, climb_weight=cost.climb_weight,
                          climb=cost.climb)
    np.testing.assert_array_equal(np.isinf(ctg), np.isinf(oracle))
    finite = np.isfinite(oracle)
    np.testing.assert_allclose(ctg[finite], oracle[finite], rtol=1e-9)
    assert ctg[goal] == 0.0
    assert np.all(np.isinf(ctg[occ]))


def test_cost_to_go_is_asymmetric_when_climbing_costs():
    g = grid((1, 1, 4))
    up = cost_to_go(Problem(g, (0, 0, 0), (0, 0, 3), cost=CostModel(2.0)))
    down = cost_to_go(Problem(g, (0, 0, 0), (0, 0, 0), cost=CostModel(2.0)))
    assert up[0, 0, :].tolist() == [9.0, 6.0, 3.0, 0.0]
    assert down[0, 0, :].tolist() == [0.0, 1.0, 2.0, 3.0]


@settings(max_examples=30, deadline=None)
@given(maps, costs, st.sampled_from(["strict", "loose"]), st.data())
def test_cost_to_go_agrees_with_astar_from_every_cell(occ, cost, corner, data):
    free = np.argwhere(~occ)
    assume(len(free) >= 1)
    goal = tuple(int(v) for v in free[data.draw(st.integers(0, len(free) - 1))])
    g = VoxelGrid(occ)
    ctg = cost_to_go(Problem(g, goal, goal, cost=cost, corner=corner))
    for s in free[:10]:
        r = AStar().solve(Problem(g, tuple(s), goal, cost=cost, corner=corner))
        if r.solved:
            assert r.cost == pytest.approx(ctg[tuple(s)], rel=1e-9)
        else:
            assert np.isinf(ctg[tuple(s)])
