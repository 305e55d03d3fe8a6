"""CostModel: W = L + k*h (paper eq. 10), its edge costs and its lower bound."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from antpath import CostModel, InvalidParameterError, PathCost, Problem, VoxelGrid, cost_to_go
from antpath.problem import MOVES

R2, R3 = math.sqrt(2), math.sqrt(3)
cells = st.tuples(st.integers(-20, 20), st.integers(-20, 20), st.integers(-20, 20))
weights = st.sampled_from([0.0, 0.5, 1.0, 2.5])
climbs = st.sampled_from(["ascent", "abs"])


def test_defaults_are_the_papers():
    c = CostModel()
    assert c.climb_weight == 1.0 and c.climb == "ascent"     # Table 1: k = 1
    assert c.to_dict() == {"climb_weight": 1.0, "climb": "ascent"}


def test_is_frozen_and_stores_a_float():
    c = CostModel(climb_weight=2)
    assert type(c.climb_weight) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.climb_weight = 3.0
    assert CostModel(2) == CostModel(2.0, "ascent") != CostModel(2.0, "abs")


@pytest.mark.parametrize("k", [-0.1, float("nan"), float("inf"), -float("inf")])
def test_rejects_bad_climb_weight(k):
    with pytest.raises(InvalidParameterError, match="climb weight"):
        CostModel(climb_weight=k)


@pytest.mark.parametrize("mode", ["up", "", "ABS", None])
def test_rejects_unknown_climb_mode(mode):
    with pytest.raises(InvalidParameterError, match="ascent, abs"):
        CostModel(climb=mode)


@pytest.mark.parametrize("k", [None, "steep"])
def test_non_numeric_climb_weight_is_an_antpath_error(k):
    with pytest.raises(InvalidParameterError):
        CostModel(climb_weight=k)


# ------------------------------------------------------------------ worked by hand
PATH = [(0, 0, 0), (1, 1, 1), (2, 1, 1), (2, 1, 0), (2, 1, 1)]
# steps: (1,1,1) sqrt3 up 1; (1,0,0) 1; (0,0,-1) 1 down 1; (0,0,1) 1 up 1


@pytest.mark.parametrize("k, mode, cell_size, L, h", [
    (1.0, "ascent", 1.0, R3 + 3, 2.0),
    (1.0, "abs", 1.0, R3 + 3, 3.0),
    (0.0, "abs", 1.0, R3 + 3, 3.0),
    (2.5, "ascent", 0.5, (R3 + 3) * 0.5, 1.0),
    (2.5, "abs", 2.0, (R3 + 3) * 2.0, 6.0),
])
def test_path_cost_by_hand(k, mode, cell_size, L, h):
    pc = CostModel(k, mode).path_cost(PATH, cell_size)
    assert isinstance(pc, PathCost)
    assert pc.length == pytest.approx(L, rel=1e-12)
    assert pc.climb == pytest.approx(h, rel=1e-12)
    assert pc.cost == pytest.approx(L + k * h, rel=1e-12)


@pytest.mark.parametrize("path", [[(3, 4, 5)], np.empty((0, 3))])
def test_path_cost_of_a_trivial_path_is_zero(path):
    assert CostModel().path_cost(path) == PathCost(0.0, 0.0, 0.0)


def test_edge_costs_of_the_26_moves():
    c = CostModel(2.0, "ascent")
    e = c.edge_costs(MOVES, 0.5)
    norm = np.sqrt((MOVES ** 2).sum(axis=1))
    expected = (norm + 2.0 * np.maximum(MOVES[:, 2], 0)) * 0.5
    np.testing.assert_allclose(e, expected, rtol=0, atol=1e-15)
    assert sorted(set(np.round(e, 9))) == sorted({round(v, 9) for v in
                                                  (0.5, R2 / 2, R3 / 2, 1.5, R2 / 2 + 1,
                                                   R3 / 2 + 1)})
    assert np.all(CostModel(2.0, "abs").edge_costs(MOVES, 0.5) >= e)


@given(weights, climbs, st.sampled_from([0.25, 1.0, 3.0]))
def test_edge_costs_agree_with_path_cost(k, mode, cell_size):
    c = CostModel(k, mode)
    e = c.edge_costs(MOVES, cell_size)
    for d, w in zip(MOVES, e, strict=True):
        assert c.path_cost([(0, 0, 0), tuple(d)], cell_size).cost == pytest.approx(w,
                                                                                   rel=1e-14)


def test_ascent_is_directional_and_abs_is_not():
    up = [(0, 0, 0), (0, 0, 1), (0, 0, 2)]
    down = up[::-1]
    a = CostModel(3.0, "ascent")
    assert a.path_cost(up).cost == pytest.approx(2 + 3 * 2)
    assert a.path_cost(down).cost == pytest.approx(2)
    b = CostModel(3.0, "abs")
    assert b.path_cost(up).cost == b.path_cost(down).cost == pytest.approx(8)


# ------------------------------------------------------------------ lower bound
@pytest.mark.parametrize("a, b, k, mode, expected", [
    ((0, 0, 0), (0, 0, 0), 1.0, "ascent", 0.0),
    ((0, 0, 0), (5, 0, 0), 1.0, "ascent", 5.0),
    ((0, 0, 0), (3, 3, 0), 1.0, "ascent", 3 * R2),
    ((0, 0, 0), (4, 2, 1), 1.0, "ascent", R3 + R2 + 2 + 1),
    ((4, 2, 1), (0, 0, 0), 1.0, "ascent", R3 + R2 + 2),
    ((4, 2, 1), (0, 0, 0), 1.0, "abs", R3 + R2 + 2 + 1),
    ((0, 0, 0), (1, 2, 7), 0.5, "ascent", R3 + R2 + 5 + 3.5),
])
def test_lower_bound_by_hand(a, b, k, mode, expected):
    assert CostModel(k, mode).lower_bound(a, b) == pytest.approx(expected, rel=1e-12)
    assert CostModel(k, mode).lower_bound(a, b, 0.2) == pytest.approx(0.2 * expected,
                                                                      rel=1e-12)


@given(cells, cells, weights, climbs)
def test_lower_bound_is_consistent(a, goal, k, mode):
    """h(a) <= c(a, b) + h(b) for every move a -> b: what A* needs to be exact."""
    c = CostModel(k, mode)
    ha = c.lower_bound(a, goal)
    for d, w in zip(MOVES, c.edge_costs(MOVES, 1.0), strict=True):
        b = tuple(int(v) for v in np.add(a, d))
        assert ha <= w + c.lower_bound(b, goal) + 1e-9


@given(cells, cells, weights, climbs)
def test_lower_bound_never_exceeds_a_direct_staircase(a, b, k, mode):
    """A straight-line staircase of moves realises the bound in empty space."""
    c = CostModel(k, mode)
    d = np.subtract(b, a)
    steps = [tuple(np.sign(np.where(np.abs(d) > i, d, 0))) for i in range(int(np.abs(d).max()))]
    path = np.cumsum([tuple(a)] + steps, axis=0)
    assert tuple(path[-1]) == tuple(b)
    assert c.lower_bound(a, b) <= c.path_cost(path).cost + 1e-9


@pytest.mark.parametrize("k, mode", [(0.0, "ascent"), (1.0, "ascent"), (2.0, "abs")])
def test_lower_bound_is_exact_in_an_empty_room(k, mode):
    """With no obstacles the octile bound is attained, so it equals the exact cost-to-go."""
    grid = VoxelGrid(np.zeros((5, 4, 3), bool), cell_size=0.5)
    goal = (3, 1, 2)
    p = Problem(grid, (0, 0, 0), goal, cost=CostModel(k, mode))
    exact = cost_to_go(p)
    for cell in np.ndindex(grid.shape):
        assert exact[cell] == pytest.approx(p.cost.lower_bound(cell, goal, 0.5), abs=1e-12)
